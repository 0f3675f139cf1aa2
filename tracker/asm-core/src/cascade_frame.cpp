// The regression search's frame: the update basis and the normalised frame of a stage (cascade.h).
#include <algorithm>
#include <cmath>

#include "avateer/asm_core/cascade.h"

namespace avateer::asm_core {

Eigen::MatrixXd update_basis(const ShapeModel& shape) {
  const Eigen::Index n2 = shape.mean.size(), n = n2 / 2, m = shape.mode_count();
  Eigen::MatrixXd c(n2, 4 + m);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = shape.mean[2 * i], y = shape.mean[2 * i + 1];
    c(2 * i, 0) = x, c(2 * i + 1, 0) = y;     // scale
    c(2 * i, 1) = -y, c(2 * i + 1, 1) = x;    // rotation
    c(2 * i, 2) = 1, c(2 * i + 1, 2) = 0;     // x translation
    c(2 * i, 3) = 0, c(2 * i + 1, 3) = 1;     // y translation
  }
  if (m > 0) c.rightCols(m) = shape.eigenvectors;
  // Modified Gram-Schmidt, twice for the columns that lose most of their length.
  Eigen::MatrixXd out(n2, 4 + m);
  Eigen::Index kept = 0;
  for (Eigen::Index j = 0; j < c.cols(); ++j) {
    Eigen::VectorXd v = c.col(j);
    const double length = v.norm();
    for (int pass = 0; pass < 2; ++pass) {
      for (Eigen::Index k = 0; k < kept; ++k) v -= out.col(k).dot(v) * out.col(k);
    }
    const double left = v.norm();
    if (!(left > 1e-6 * std::max(length, 1e-300))) continue;   // a direction already spanned
    out.col(kept++) = v / left;
  }
  return out.leftCols(kept);
}

int frame_half_side(const ShapeModel& shape, const CascadeStage& stage) {
  double r_max = 0;
  for (Eigen::Index i = 0; i < shape.landmark_count(); ++i) {
    r_max = std::max(r_max, std::hypot(shape.mean[2 * i], shape.mean[2 * i + 1]));
  }
  return static_cast<int>(std::ceil((r_max + kFrameMargin + stage.patch_half) * stage.frame_radius));
}

Similarity image_to_frame(const Similarity& pose, const CascadeStage& stage, int half_side) {
  // frame = R T^-1(x) + c: the inverse pose scaled by R, then moved to the canvas centre.
  const Similarity inv = pose.inverse();
  Similarity f{stage.frame_radius * inv.a, stage.frame_radius * inv.b, stage.frame_radius * inv.t};
  f.t += Eigen::Vector2d(half_side, half_side);
  return f;
}

}  // namespace avateer::asm_core
