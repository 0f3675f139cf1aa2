// Flip augmentation (flip.h).
#include "avateer/trainer/flip.h"

#include <opencv2/core.hpp>
#include <string>

namespace avateer::trainer {

Status check_mirror(const std::vector<int>& mirror, int n) {
  auto invalid = [](const std::string& what) { return Error(ErrorKind::kInvalid, "flip", "mirror", what); };
  if (static_cast<int>(mirror.size()) != n) {
    return invalid("expected " + std::to_string(n) + " entries, found " + std::to_string(mirror.size()));
  }
  for (int i = 0; i < n; ++i) {
    const int m = mirror[static_cast<std::size_t>(i)];
    if (m < 0 || m >= n) return invalid("entry " + std::to_string(i) + " is " + std::to_string(m) + ", outside 0.." + std::to_string(n - 1));
    if (mirror[static_cast<std::size_t>(m)] != i) {
      return invalid("not an involution: mirror[" + std::to_string(i) + "] = " + std::to_string(m) + " but mirror[" + std::to_string(m) +
                     "] = " + std::to_string(mirror[static_cast<std::size_t>(m)]));
    }
  }
  return Ok{};
}

Result<Eigen::MatrixX2d> flip_shape(const Eigen::MatrixX2d& shape, int image_width, const std::vector<int>& mirror) {
  Status ok = check_mirror(mirror, static_cast<int>(shape.rows()));
  if (!ok) return ok.error();
  Eigen::MatrixX2d out(shape.rows(), 2);
  for (Eigen::Index i = 0; i < shape.rows(); ++i) {
    const Eigen::Index m = mirror[static_cast<std::size_t>(i)];
    out(i, 0) = image_width - 1 - shape(m, 0);
    out(i, 1) = shape(m, 1);
  }
  return out;
}

Result<TrainingSample> flip_sample(const TrainingSample& sample, const std::vector<int>& mirror) {
  if (sample.image.empty()) return Error(ErrorKind::kInvalid, "flip_sample", "image", "is empty");
  Result<Eigen::MatrixX2d> s = flip_shape(sample.shape, sample.image.cols, mirror);
  if (!s) return s.error();
  TrainingSample out;
  cv::flip(sample.image, out.image, 1);
  out.shape = std::move(s).value();
  return out;
}

}  // namespace avateer::trainer
