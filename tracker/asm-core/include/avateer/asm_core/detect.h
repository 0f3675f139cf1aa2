// avateer/asm_core/detect.h — finding faces, and where a face box puts the model's mean shape.
//
// Detection is OpenCV's Viola-Jones Haar cascade (Debian's opencv-data,
// haarcascade_frontalface_alt2.xml by default), run on the histogram-equalised grey image. Large
// images are shrunk first (DetectOptions::max_image_side) for speed; boxes are always returned in
// the input image's pixels, largest first.
//
// Placement (BoxPlacement, model.h) is learned by the trainer from the same detector: the mean
// shape's centroid goes to  box centre + (dx, dy) * box width  and its RMS radius becomes
// scale * box width, upright (no rotation). box_for_shape() is its inverse: the box that would
// place the mean exactly at a given shape's centroid and size ("the ground-truth box": what a
// perfect detector would return for that face).
//
//   Result<FaceDetector> d = FaceDetector::load();                 // default cascade
//   if (!d) return d.error();                                      // names the file
//   Result<std::vector<FaceBox>> boxes = d->detect(image);         // largest first
//   Eigen::MatrixX2d start = place_in_box(model, (*boxes)[0]);     // N x 2, image pixels
//
// Failure: load() fails (kIo) naming the cascade file when it is missing or OpenCV cannot read it;
// detect() fails (kInvalid) on an empty image or an unsupported type. No face is not a failure:
// an empty list. OpenCV exceptions never leave this module.
// Thread safety: a FaceDetector is used by one thread at a time (OpenCV's cascade keeps scratch);
// the free functions are pure.
// Tests: tests/tracker/asm_detect_test.cpp.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/asm_core/model.h"
#include "avateer/asm_core/similarity.h"
#include "avateer/data_schema/result.h"

namespace avateer::asm_core {

inline constexpr std::string_view kDefaultCascadePath =
    "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";

// An axis-aligned box in image pixels (x right, y down, 0-based): the top-left corner and size.
struct FaceBox {
  double x = 0, y = 0, width = 0, height = 0;
  Eigen::Vector2d centre() const { return {x + 0.5 * width, y + 0.5 * height}; }
  bool operator==(const FaceBox&) const = default;
};

struct DetectOptions {
  std::filesystem::path cascade = std::filesystem::path(kDefaultCascadePath);
  double scale_factor = 1.1;        // > 1: the step between detection scales
  int min_neighbours = 3;           // >= 0: overlapping hits a face needs (OpenCV minNeighbors)
  double min_face_fraction = 0.08;  // smallest face width, as a share of the image's shorter side
  int max_image_side = 1024;        // larger images are shrunk to this longer side before detection
};

class FaceDetector {
 public:
  // Loads the cascade. Fails (kIo) naming options.cascade if it is missing or unreadable, and
  // (kInvalid) on options out of range.
  static Result<FaceDetector> load(const DetectOptions& options = {});

  FaceDetector(FaceDetector&&) noexcept;
  FaceDetector& operator=(FaceDetector&&) noexcept;
  ~FaceDetector();

  // Faces in `image` (grey, BGR or BGRA; 8-bit), largest area first (ties: top-left first).
  Result<std::vector<FaceBox>> detect(const cv::Mat& image);

  // The cascade file's stem, e.g. "haarcascade_frontalface_alt2": BoxPlacement::detector.
  const std::string& name() const;

 private:
  struct Impl;
  explicit FaceDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The stem of a cascade path, as FaceDetector::name() gives it.
std::string detector_name(const std::filesystem::path& cascade);

// The pose (model frame -> image) that `placement` gives for `box` (see the header comment).
Similarity box_pose(const BoxPlacement& placement, const FaceBox& box);

// The model's mean shape placed in `box`: N x 2, image pixels.
Eigen::MatrixX2d place_in_box(const AsmModel& model, const FaceBox& box);

// The box that `placement` maps onto `shape`'s centroid and RMS radius (requires a shape of
// non-zero size). With the detector's own placement this is the ground-truth box of a face.
FaceBox box_for_shape(const BoxPlacement& placement, const Eigen::MatrixX2d& shape);

// The bounding box of a shape's points.
FaceBox shape_bounds(const Eigen::MatrixX2d& shape);

// Which of `boxes` is the detection of the face whose landmarks are `shape`: among boxes whose
// centre is within half a box width of the centre of shape_bounds(shape) and whose width is 0.4
// to 2.5 times the bounds' width, the one with the nearest centre; none when no box qualifies.
std::optional<std::size_t> match_box(const std::vector<FaceBox>& boxes, const Eigen::MatrixX2d& shape);

}  // namespace avateer::asm_core
