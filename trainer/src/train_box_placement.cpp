// Step 4 of training: where a detector box puts the mean shape (train.h).
#include <cmath>
#include <string>

#include "avateer/trainer/train.h"

namespace avateer::trainer {
namespace {

// The options of the detector `detector` names (TrainOptions::detector_cascade).
asm_core::DetectOptions detector_options(const std::string& detector, asm_core::DetectOptions o) {
  if (detector == asm_core::kDlibHogName) {
    o.kind = asm_core::DetectorKind::kDlibHog;
  } else {
    o.kind = asm_core::DetectorKind::kHaarCascade;
    o.cascade = detector;
  }
  return o;
}

}  // namespace

Result<PlacementResult> learn_box_placement(const std::vector<TrainingSample>& samples, const std::string& detector_spec,
                                            const asm_core::DetectOptions& detect, bool symmetric, const Progress& progress) {
  PlacementResult out;
  double sx = 0, sy = 0, ss = 0;
  const int total = static_cast<int>(samples.size());
  std::optional<asm_core::FaceDetector> detector;
  if (!detector_spec.empty()) {
    Result<asm_core::FaceDetector> d = asm_core::FaceDetector::load(detector_options(detector_spec, detect));
    if (!d) return d.error();
    detector.emplace(std::move(d).value());
    out.placement.detector = detector->name();
  } else {
    out.placement.detector = std::string(asm_core::kShapeBoundsName);
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const TrainingSample& s = samples[k];
    const Eigen::RowVector2d c = s.shape.colwise().mean();
    const double radius = std::sqrt((s.shape.rowwise() - c).rowwise().squaredNorm().mean());
    asm_core::FaceBox box;
    ++out.tried;
    out.boxes.emplace_back();
    if (detector) {
      Result<std::vector<asm_core::FaceBox>> boxes = detector->detect(s.image);
      if (!boxes) return boxes.error().with_source("learn_box_placement: samples[" + std::to_string(k) + "]");
      const std::optional<std::size_t> m = asm_core::match_box(*boxes, s.shape);
      if (progress) progress(static_cast<int>(k) + 1, total);
      if (!m) continue;
      box = (*boxes)[*m];
    } else {
      box = asm_core::shape_bounds(s.shape);
    }
    if (!(box.width > 0)) continue;
    out.boxes.back() = box;
    ++out.matched;
    sx += (c.x() - box.centre().x()) / box.width;
    sy += (c.y() - box.centre().y()) / box.width;
    ss += radius / box.width;
  }
  if (out.matched == 0) {
    return Error(ErrorKind::kInvalid, "learn_box_placement", "samples",
                 "the detector (" + detector_spec + ") found no face matching the landmarks in any of " + std::to_string(out.tried) +
                     " training images; train with detector_cascade empty to place by shape bounds");
  }
  out.placement.dx = symmetric ? 0.0 : sx / out.matched;
  out.placement.dy = sy / out.matched;
  out.placement.scale = ss / out.matched;
  return out;
}

}  // namespace avateer::trainer
