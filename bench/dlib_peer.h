// bench/dlib_peer.h — dlib's face detector, 68-point predictor and predictor trainer behind our own
// types, so that dlib's headers (slow to compile) are included by one file only, dlib_peer.cpp.
//
// The peer we measure against (../shared/data/README.md, "Peers to measure against"):
// - dlib::frontal_face_detector (HOG + linear SVM, 5 poses), threshold 0, on the image as given.
//   It finds faces from about 80 px wide: look for smaller ones on a 2x copy (detect_faces does
//   both when asked).
// - dlib::shape_predictor (Kazemi & Sullivan 2014, an ensemble of regression trees), either the
//   300-W model of Debian's libdlib-data or one trained by dlib::shape_predictor_trainer with its
//   default settings (cascade 10, depth 4, 500 trees per level, nu 0.1, oversampling 20, feature
//   pool 400, lambda 0.1, 20 test splits).
// Images are OpenCV matrices (8-bit BGR or gray), wrapped with dlib::cv_image: Debian's
// dlib::load_image decodes these JPEG/PNG files wrongly. dlib's shapes are integer pixels
// (dlib::point): points are rounded on the way in and come back as whole pixels.
//
//   DlibDetector det;
//   std::vector<cv::Rect> faces = det.detect(bgr);
//   auto sp = DlibShapePredictor::load("/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
//   Eigen::MatrixX2d pts = sp->predict(bgr, faces[0]);          // 68 x 2, 0-based pixels
//
// Thread safety: a DlibDetector is not (it keeps scratch buffers), use one per thread; a
// DlibShapePredictor is immutable and may be shared. dlib exceptions do not leave dlib_peer.cpp.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::bench {

class DlibDetector {
 public:
  DlibDetector();
  ~DlibDetector();
  DlibDetector(DlibDetector&&) noexcept;
  DlibDetector& operator=(DlibDetector&&) noexcept;

  // Faces in an 8-bit BGR or gray image, in its pixels, best score first.
  std::vector<cv::Rect> detect(const cv::Mat& image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class DlibShapePredictor {
 public:
  // Reads a dlib shape_predictor file. Fails (kIo) naming the file when it cannot be read or is not one.
  static Result<DlibShapePredictor> load(const std::filesystem::path& path);

  int num_parts() const;

  // The parts (num_parts() x 2, 0-based pixels of `image`) for the face in `box`, in an 8-bit BGR
  // or gray image.
  Eigen::MatrixX2d predict(const cv::Mat& image, const cv::Rect& box) const;

 private:
  friend struct DlibTraining;
  struct Impl;
  DlibShapePredictor() = default;
  std::shared_ptr<const Impl> impl_;  // never null
};

// One training face: an 8-bit gray image, the face box the predictor will be given at test time,
// and its ground-truth points (P x 2, 0-based pixels). The image is borrowed, not copied.
struct DlibTrainSample {
  cv::Mat gray;
  cv::Rect box;
  Eigen::MatrixX2d points;
};

struct DlibTrainOptions {
  int threads = 0;  // dlib's default, 0: train in the calling thread (the result does not depend on it)
};

// dlib::shape_predictor_trainer with default settings on the samples (every sample the same point
// count, at least one). Fails (kInvalid) on bad samples or when dlib refuses them.
Result<DlibShapePredictor> train_dlib_shape_predictor(const std::vector<DlibTrainSample>& samples, const DlibTrainOptions& options = {});

}  // namespace avateer::bench
