// avateer/asm_core/landmarker.h — a trained model with its face detector and searcher: faces in,
// landmarks out. What avateer-fit, avateer-eval and the tracker run.
//
//   Result<Landmarker> lm = Landmarker::create(read_model("face.avtm").value());
//   auto faces = lm->find_faces(image);          // every detected face, largest first
//   for (const LandmarkedFace& f : *faces) write_pts(..., f.points68);
//
// The detector is the model's own: BoxPlacement::detector names the detector the box statistics
// were learned for (options_for_detector, detect.h). "dlib_hog_frontal" (what avateer-train learns
// by default) runs dlib's HOG detector; a cascade's name, e.g. "haarcascade_frontalface_alt2" (every
// model trained before dlib became the default), runs that cascade, found in the folder of
// DetectOptions::cascade (opencv-data's by default). `detect` supplies the other settings (the
// upsampling rule, the Haar parameters); its kind and cascade are replaced by the model's. A model
// whose placement was learned from shape bounds ("shape_bounds") has no detector of its own:
// `detect` is used as given (dlib HOG by default), with a warning in `detector_note`.
// Thread safety: a Landmarker is one thread's.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/model.h"
#include "avateer/asm_core/search.h"
#include "avateer/data_schema/result.h"

namespace avateer::asm_core {

struct LandmarkedFace {
  FaceBox box;                // the detection it started from
  FitResult fit;              // N landmarks (image pixels, 0-based), quality, ...
  Eigen::MatrixX2d points68;  // 68 x 2: fit.shape at model.ibug68 (empty when the model has no map)
};

class Landmarker {
 public:
  // Fails as Searcher::create and FaceDetector::load do (e.g. kIo naming the cascade file an old
  // model names when opencv-data is missing). The detector is the model's (see above).
  static Result<Landmarker> create(AsmModel model, DetectOptions detect = {}, const SearchOptions& search = {});

  // The detector's boxes, largest first.
  Result<std::vector<FaceBox>> detect(const cv::Mat& image);
  // The model fitted from one box.
  Result<LandmarkedFace> fit(const cv::Mat& image, const FaceBox& box);
  // Tracking: the model fitted from the previous frame's shape (N x 2, image pixels), starting at
  // SearchOptions::tracking_start_level.
  Result<LandmarkedFace> track(const cv::Mat& image, const Eigen::MatrixX2d& previous);
  // detect, then fit every box (largest first). No face: an empty list, not an error.
  Result<std::vector<LandmarkedFace>> find_faces(const cv::Mat& image);

  // shape's rows at model().ibug68 (68 x 2); empty when the model has no 68-point map.
  Eigen::MatrixX2d points68(const Eigen::MatrixX2d& shape) const;

  const AsmModel& model() const;
  const std::string& detector_note() const;  // empty, or why the model's own detector is not used
  const std::string& detector_name() const;  // FaceDetector::name() of the detector in use

  Landmarker(Landmarker&&) noexcept;
  Landmarker& operator=(Landmarker&&) noexcept;
  ~Landmarker();

 private:
  struct Impl;
  explicit Landmarker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avateer::asm_core
