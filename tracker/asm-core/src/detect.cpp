// FaceDetector (detect.h): options, the chosen detector (detect_haar.cpp, detect_dlib.cpp), the
// order of its boxes; and box placement.
#include "avateer/asm_core/detect.h"

#include <algorithm>
#include <cmath>

#include "detect_backend.h"

namespace avateer::asm_core {

struct FaceDetector::Impl {
  std::unique_ptr<DetectorBackend> backend;
  std::string name;
  DetectPasses passes;
};

FaceDetector::FaceDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;
FaceDetector::~FaceDetector() = default;

std::string detector_name(const std::filesystem::path& cascade) { return cascade.stem().string(); }

std::string detector_name(const DetectOptions& options) {
  return options.kind == DetectorKind::kDlibHog ? std::string(kDlibHogName) : detector_name(options.cascade);
}

std::optional<DetectOptions> options_for_detector(const std::string& name, DetectOptions base) {
  if (name.empty() || name == kShapeBoundsName) return std::nullopt;
  if (name == kDlibHogName) {
    base.kind = DetectorKind::kDlibHog;
  } else {
    base.kind = DetectorKind::kHaarCascade;
    base.cascade = base.cascade.parent_path() / (name + ".xml");
  }
  return base;
}

namespace {

Status validate(const DetectOptions& o) {
  auto invalid = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "FaceDetector::load", field, what); };
  if (o.kind != DetectorKind::kDlibHog && o.kind != DetectorKind::kHaarCascade) {
    return invalid("options.kind", "expected kDlibHog or kHaarCascade, found " + std::to_string(static_cast<int>(o.kind)));
  }
  if (o.kind == DetectorKind::kDlibHog) {
    if (o.upsampling != Upsampling::kSmallOrMissed && o.upsampling != Upsampling::kNever && o.upsampling != Upsampling::kAlways) {
      return invalid("options.upsampling", "expected kSmallOrMissed, kNever or kAlways, found " + std::to_string(static_cast<int>(o.upsampling)));
    }
    if (o.upsample_below_side < 0) return invalid("options.upsample_below_side", "expected >= 0, found " + std::to_string(o.upsample_below_side));
    if (!std::isfinite(o.hog_threshold))
      return invalid("options.hog_threshold", "expected a finite number, found " + std::to_string(o.hog_threshold));
    if (o.max_upsampled_side < 64) return invalid("options.max_upsampled_side", "expected >= 64, found " + std::to_string(o.max_upsampled_side));
    return Ok{};
  }
  if (!(o.scale_factor > 1.0) || !std::isfinite(o.scale_factor)) {
    return invalid("options.scale_factor", "expected > 1, found " + std::to_string(o.scale_factor));
  }
  if (o.min_neighbours < 0) return invalid("options.min_neighbours", "expected >= 0, found " + std::to_string(o.min_neighbours));
  if (!(o.min_face_fraction >= 0 && o.min_face_fraction < 1)) {
    return invalid("options.min_face_fraction", "expected 0 <= f < 1, found " + std::to_string(o.min_face_fraction));
  }
  if (o.max_image_side < 64) return invalid("options.max_image_side", "expected >= 64, found " + std::to_string(o.max_image_side));
  return Ok{};
}

}  // namespace

Result<FaceDetector> FaceDetector::load(const DetectOptions& options) {
  if (Status s = validate(options); !s) return s.error();
  auto backend = options.kind == DetectorKind::kDlibHog ? make_dlib_hog_detector(options) : make_haar_detector(options);
  if (!backend) return backend.error();
  auto impl = std::make_unique<Impl>();
  impl->backend = std::move(backend).value();
  impl->name = detector_name(options);
  return FaceDetector(std::move(impl));
}

const std::string& FaceDetector::name() const { return impl_->name; }
const DetectPasses& FaceDetector::last_passes() const { return impl_->passes; }

Result<std::vector<FaceBox>> FaceDetector::detect(const cv::Mat& image) {
  auto invalid = [](const std::string& what) { return Error(ErrorKind::kInvalid, "FaceDetector::detect", "image", what); };
  impl_->passes = {};
  if (image.empty()) return invalid("is empty");
  if (image.depth() != CV_8U) return invalid("expected 8-bit pixels, found depth " + std::to_string(image.depth()));
  const int ch = image.channels();
  if (ch != 1 && ch != 3 && ch != 4) return invalid("expected 1, 3 or 4 channels, found " + std::to_string(ch));
  Result<std::vector<FaceBox>> found = impl_->backend->detect(image, impl_->passes);
  if (!found) return found.error();
  std::vector<FaceBox> boxes = std::move(found).value();
  std::sort(boxes.begin(), boxes.end(), [](const FaceBox& a, const FaceBox& b) {
    const double aa = a.width * a.height, ab = b.width * b.height;
    if (aa != ab) return aa > ab;
    if (a.y != b.y) return a.y < b.y;
    return a.x < b.x;
  });
  return boxes;
}

numerics::Similarity2d box_pose(const BoxPlacement& placement, const FaceBox& box) {
  numerics::Similarity2d s;
  s.a = placement.scale * box.width;
  s.b = 0;
  s.t = box.centre() + Eigen::Vector2d(placement.dx, placement.dy) * box.width;
  return s;
}

Eigen::MatrixX2d place_in_box(const AsmModel& model, const FaceBox& box) {
  const Eigen::Index n = model.shape.mean.size() / 2;
  const Eigen::MatrixX2d mean = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(model.shape.mean.data(), n, 2);
  return box_pose(model.box, box).apply(mean);
}

FaceBox box_for_shape(const BoxPlacement& placement, const Eigen::MatrixX2d& shape) {
  const Eigen::RowVector2d c = shape.colwise().mean();
  const double radius = std::sqrt((shape.rowwise() - c).rowwise().squaredNorm().mean());
  const double w = radius / placement.scale;
  const Eigen::Vector2d centre = c.transpose() - Eigen::Vector2d(placement.dx, placement.dy) * w;
  return {centre.x() - 0.5 * w, centre.y() - 0.5 * w, w, w};
}

FaceBox shape_bounds(const Eigen::MatrixX2d& shape) {
  const Eigen::RowVector2d lo = shape.colwise().minCoeff(), hi = shape.colwise().maxCoeff();
  return {lo.x(), lo.y(), hi.x() - lo.x(), hi.y() - lo.y()};
}

std::optional<std::size_t> match_box(const std::vector<FaceBox>& boxes, const Eigen::MatrixX2d& shape) {
  const FaceBox bounds = shape_bounds(shape);
  std::optional<std::size_t> best;
  double best_d = 0;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const FaceBox& b = boxes[k];
    const double d = (b.centre() - bounds.centre()).norm();
    const double ratio = b.width / std::max(bounds.width, 1e-9);
    if (d > 0.5 * b.width || ratio < 0.4 || ratio > 2.5) continue;
    if (!best || d < best_d) {
      best = k;
      best_d = d;
    }
  }
  return best;
}

}  // namespace avateer::asm_core
