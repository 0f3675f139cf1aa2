// avateer/asm_core/detect.h — finding faces, and where a face box puts the model's mean shape.
//
// Two detectors (DetectOptions::kind):
// - dlib's HOG frontal face detector (dlib::get_frontal_face_detector, Debian libdlib-dev), the
//   default. asm-core is the one module that includes dlib's detector (src/detect_dlib.cpp); the
//   tracker's dlib landmark source detects through this header too. It finds faces from about
//   80 px wide, so small images are searched on a 2x-upsampled copy. The rule
//   (Upsampling::kSmallOrMissed): an image whose shorter side is under upsample_below_side
//   (800 px) is searched at 2x only; a larger one at 1x, and at 2x only when 1x finds nothing.
//   It finds more faces than Haar: on the 1,166 crops of ../shared/data/faces68-large 1,119
//   against Haar's 1,066 (and 17 of faces68's 21 photos, as Haar); bench/detect_bench.cpp
//   (bench_detect --recall) measures it, with the time per image.
// - OpenCV's Viola-Jones Haar cascade (Debian's opencv-data, haarcascade_frontalface_alt2.xml by
//   default), run on the histogram-equalised grey image; images over max_image_side are shrunk
//   first for speed.
// Either way boxes come back in the input image's pixels, largest first. Images are read with
// OpenCV and wrapped for dlib (Debian's dlib::load_image decodes JPEGs wrongly).
//
// Placement (BoxPlacement, model.h) is learned by the trainer from the same detector, and names it
// (BoxPlacement::detector = FaceDetector::name(): "dlib_hog_frontal", or the cascade's stem such as
// "haarcascade_frontalface_alt2"): the mean shape's centroid goes to  box centre + (dx, dy) * box
// width  and its RMS radius becomes scale * box width, upright (no rotation). box_for_shape() is
// its inverse: the box that would place the mean exactly at a given shape's centroid and size
// ("the ground-truth box": what a perfect detector would return for that face).
//
//   Result<FaceDetector> d = FaceDetector::load();                 // dlib HOG, the default rule
//   if (!d) return d.error();                                      // names the file or field
//   Result<std::vector<FaceBox>> boxes = d->detect(image);         // largest first
//   Eigen::MatrixX2d start = place_in_box(model, (*boxes)[0]);     // N x 2, image pixels
//
// Failure: load() fails (kIo) naming the cascade file when it is missing or OpenCV cannot read it,
// and (kInvalid) naming the option out of range; detect() fails (kInvalid) on an empty image or an
// unsupported type (not 8-bit grey, BGR or BGRA). No face is not a failure: an empty list. OpenCV
// and dlib exceptions never leave this module.
// Thread safety: a FaceDetector is used by one thread at a time (both detectors keep scratch);
// separate FaceDetectors may run on separate threads; the free functions are pure.
// Cost: the first dlib FaceDetector::load of a process decodes dlib's built-in model (about 0.9 s
// of CPU here), later loads copy it. Per image (bench_detect, CPU time on a shared 2-core machine):
// a 360 x 288 frame about 45 ms with the rule (2x; 1x alone about 13 ms, Haar about 31 ms), a
// 1864 x 1529 photo about 350-400 ms (1x; Haar, which shrinks it to 1024 px, about 100 ms).
// Tests: tests/tracker/asm_detect_test.cpp, asm_detect_data_test.cpp (the rule on real photos),
// asm_detect_landmarker_test.cpp, asm_detect_sources_data_test.cpp.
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
#include "avateer/data_schema/result.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::asm_core {

inline constexpr std::string_view kDefaultCascadePath = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";
// FaceDetector::name() (and BoxPlacement::detector) of dlib's HOG frontal face detector.
inline constexpr std::string_view kDlibHogName = "dlib_hog_frontal";
// BoxPlacement::detector of a placement learned from shape bounds (no detector).
inline constexpr std::string_view kShapeBoundsName = "shape_bounds";

// An axis-aligned box in image pixels (x right, y down, 0-based): the top-left corner and size.
struct FaceBox {
  double x = 0, y = 0, width = 0, height = 0;
  Eigen::Vector2d centre() const { return {x + 0.5 * width, y + 0.5 * height}; }
  bool operator==(const FaceBox&) const = default;
};

enum class DetectorKind {
  kDlibHog,      // dlib's HOG frontal face detector (the default)
  kHaarCascade,  // OpenCV's Haar cascade DetectOptions::cascade
};

// When dlib's detector searches a 2x-upsampled copy (cv::resize, bilinear) of the image.
enum class Upsampling {
  kSmallOrMissed,  // the default: 2x only when the shorter side < upsample_below_side; else 1x,
                   // then 2x only when 1x found no face
  kNever,          // 1x only
  kAlways,         // 2x only
};

struct DetectOptions {
  DetectorKind kind = DetectorKind::kDlibHog;
  // dlib HOG.
  Upsampling upsampling = Upsampling::kSmallOrMissed;
  int upsample_below_side = 800;  // >= 0, pixels: kSmallOrMissed's shorter-side threshold
  double hog_threshold = 0.0;     // dlib's adjust_threshold: > 0 fewer, surer boxes; finite
  int max_upsampled_side = 6000;  // >= 64: no 2x pass when the copy's longer side would exceed it
                                  // (a guard on memory; faces68's largest photo, 2606 px, passes)
  // Haar cascade.
  std::filesystem::path cascade = std::filesystem::path(kDefaultCascadePath);
  double scale_factor = 1.1;        // > 1: the step between detection scales
  int min_neighbours = 3;           // >= 0: overlapping hits a face needs (OpenCV minNeighbors)
  double min_face_fraction = 0.08;  // smallest face width, as a share of the image's shorter side
  int max_image_side = 1024;        // larger images are shrunk to this longer side before detection
};

// What the last FaceDetector::detect() ran: which passes (for tests and benches; Haar runs "1x"
// on its possibly shrunk image).
struct DetectPasses {
  bool at_1x = false;
  bool at_2x = false;
  bool operator==(const DetectPasses&) const = default;
};

class FaceDetector {
 public:
  // Makes the detector options.kind names: dlib's (its model is built into dlib) or the cascade
  // options.cascade (fails (kIo) naming it if it is missing or unreadable). Fails (kInvalid) on
  // options out of range, naming the field.
  static Result<FaceDetector> load(const DetectOptions& options = {});

  FaceDetector(FaceDetector&&) noexcept;
  FaceDetector& operator=(FaceDetector&&) noexcept;
  ~FaceDetector();

  // Faces in `image` (grey, BGR or BGRA; 8-bit), largest area first (ties: top-left first).
  Result<std::vector<FaceBox>> detect(const cv::Mat& image);

  // kDlibHogName, or the cascade file's stem, e.g. "haarcascade_frontalface_alt2":
  // BoxPlacement::detector.
  const std::string& name() const;
  // The passes the last detect() ran (both false before the first).
  const DetectPasses& last_passes() const;

 private:
  struct Impl;
  explicit FaceDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The stem of a cascade path, as FaceDetector::name() gives it.
std::string detector_name(const std::filesystem::path& cascade);
// FaceDetector::name() of the detector `options` make.
std::string detector_name(const DetectOptions& options);

// The options of the detector a BoxPlacement::detector names, keeping `base`'s other settings:
// kDlibHogName gives kDlibHog; any other name N gives kHaarCascade with the cascade
// base.cascade.parent_path() / "N.xml" (opencv-data's folder by default). kShapeBoundsName and ""
// name no detector: std::nullopt.
std::optional<DetectOptions> options_for_detector(const std::string& name, DetectOptions base = {});

// The pose (model frame -> image) that `placement` gives for `box` (see the header comment).
numerics::Similarity2d box_pose(const BoxPlacement& placement, const FaceBox& box);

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
