// Haar-cascade face detection and box placement (detect.h).
#include "avateer/asm_core/detect.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <system_error>

namespace avateer::asm_core {

struct FaceDetector::Impl {
  cv::CascadeClassifier cascade;
  DetectOptions options;
  std::string name;
  cv::Mat grey, small;
  std::vector<cv::Rect> hits;
};

FaceDetector::FaceDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;
FaceDetector::~FaceDetector() = default;

std::string detector_name(const std::filesystem::path& cascade) { return cascade.stem().string(); }

Result<FaceDetector> FaceDetector::load(const DetectOptions& options) {
  const std::string path = options.cascade.string();
  auto invalid = [](const std::string& field, const std::string& what) {
    return Error(ErrorKind::kInvalid, "FaceDetector::load", field, what);
  };
  if (!(options.scale_factor > 1.0) || !std::isfinite(options.scale_factor)) {
    return invalid("options.scale_factor", "expected > 1, found " + std::to_string(options.scale_factor));
  }
  if (options.min_neighbours < 0) return invalid("options.min_neighbours", "expected >= 0, found " + std::to_string(options.min_neighbours));
  if (!(options.min_face_fraction >= 0 && options.min_face_fraction < 1)) {
    return invalid("options.min_face_fraction", "expected 0 <= f < 1, found " + std::to_string(options.min_face_fraction));
  }
  if (options.max_image_side < 64) return invalid("options.max_image_side", "expected >= 64, found " + std::to_string(options.max_image_side));
  std::error_code ec;
  if (!std::filesystem::is_regular_file(options.cascade, ec)) {
    return Error(ErrorKind::kIo, path, "", "Haar cascade file not found (Debian package opencv-data installs "
                 + std::string(kDefaultCascadePath) + ")");
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->name = detector_name(options.cascade);
  try {
    if (!impl->cascade.load(path) || impl->cascade.empty()) {
      return Error(ErrorKind::kIo, path, "", "OpenCV could not load this file as a Haar cascade");
    }
  } catch (const cv::Exception& e) {
    return Error(ErrorKind::kIo, path, "", std::string("OpenCV could not load this file as a Haar cascade: ") + e.what());
  }
  return FaceDetector(std::move(impl));
}

const std::string& FaceDetector::name() const { return impl_->name; }

Result<std::vector<FaceBox>> FaceDetector::detect(const cv::Mat& image) {
  auto invalid = [](const std::string& what) { return Error(ErrorKind::kInvalid, "FaceDetector::detect", "image", what); };
  if (image.empty()) return invalid("is empty");
  if (image.depth() != CV_8U) return invalid("expected 8-bit pixels, found depth " + std::to_string(image.depth()));
  const int ch = image.channels();
  if (ch != 1 && ch != 3 && ch != 4) return invalid("expected 1, 3 or 4 channels, found " + std::to_string(ch));
  Impl& d = *impl_;
  std::vector<FaceBox> boxes;
  try {
    if (ch == 1) {
      d.grey = image;
    } else {
      cv::cvtColor(image, d.grey, ch == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    }
    const int longer = std::max(image.cols, image.rows);
    double shrink = 1.0;
    if (longer > d.options.max_image_side) {
      shrink = static_cast<double>(d.options.max_image_side) / longer;
      cv::resize(d.grey, d.small, cv::Size(), shrink, shrink, cv::INTER_AREA);
    } else {
      d.small = d.grey.clone();
    }
    cv::equalizeHist(d.small, d.small);
    const int min_side = static_cast<int>(d.options.min_face_fraction * std::min(d.small.cols, d.small.rows));
    d.hits.clear();
    d.cascade.detectMultiScale(d.small, d.hits, d.options.scale_factor, d.options.min_neighbours, 0,
                               cv::Size(min_side, min_side));
    boxes.reserve(d.hits.size());
    for (const cv::Rect& r : d.hits) {
      boxes.push_back({r.x / shrink, r.y / shrink, r.width / shrink, r.height / shrink});
    }
  } catch (const cv::Exception& e) {
    return invalid(std::string("OpenCV: ") + e.what());
  }
  std::sort(boxes.begin(), boxes.end(), [](const FaceBox& a, const FaceBox& b) {
    const double aa = a.width * a.height, ab = b.width * b.height;
    if (aa != ab) return aa > ab;
    if (a.y != b.y) return a.y < b.y;
    return a.x < b.x;
  });
  return boxes;
}

Similarity box_pose(const BoxPlacement& placement, const FaceBox& box) {
  Similarity s;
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
