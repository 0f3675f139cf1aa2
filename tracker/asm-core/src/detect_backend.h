// The detectors behind FaceDetector (detect.h): one per DetectorKind, each in its own file
// (detect_haar.cpp, detect_dlib.cpp). Private to asm-core.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "avateer/asm_core/detect.h"

namespace avateer::asm_core {

class DetectorBackend {
 public:
  virtual ~DetectorBackend() = default;
  // Faces in `image` (already checked: non-empty, 8-bit, 1, 3 or 4 channels), in its pixels, in
  // any order; `passes` says which passes ran. Third-party exceptions are caught inside.
  virtual Result<std::vector<FaceBox>> detect(const cv::Mat& image, DetectPasses& passes) = 0;
};

// Options already validated by FaceDetector::load.
Result<std::unique_ptr<DetectorBackend>> make_haar_detector(const DetectOptions& options);
Result<std::unique_ptr<DetectorBackend>> make_dlib_hog_detector(const DetectOptions& options);

}  // namespace avateer::asm_core
