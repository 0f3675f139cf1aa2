// The regression search's update (step 4) and the normalised frame of a stage (cascade.h).
#include <algorithm>
#include <cmath>

#include "avateer/asm_core/cascade.h"

namespace avateer::asm_core {

numerics::Similarity2d update_similarity(const Eigen::VectorXd& u) {
  const double alpha = std::clamp(u[0], -0.5, 1.0), beta = std::clamp(u[1], -1.0, 1.0);
  return numerics::Similarity2d{1 + alpha, beta, Eigen::Vector2d(u[2], u[3])};
}

Eigen::VectorXd update_toward(const numerics::Similarity2d& pose, const Eigen::VectorXd& b, const numerics::Similarity2d& target_pose,
                              const Eigen::VectorXd& target_b) {
  const numerics::Similarity2d rel = pose.inverse() * target_pose;
  Eigen::VectorXd u(4 + b.size());
  u << rel.a - 1, rel.b, rel.t.x(), rel.t.y(), target_b - b;
  return u;
}

int frame_half_side(const ShapeModel& shape, const CascadeStage& stage) {
  double r_max = 0;
  for (Eigen::Index i = 0; i < shape.landmark_count(); ++i) {
    r_max = std::max(r_max, std::hypot(shape.mean[2 * i], shape.mean[2 * i + 1]));
  }
  return static_cast<int>(std::ceil((r_max + kFrameMargin + stage.patch_half) * stage.frame_radius));
}

numerics::Similarity2d image_to_frame(const numerics::Similarity2d& pose, const CascadeStage& stage, int half_side) {
  // frame = R T^-1(x) + c: the inverse pose scaled by R, then moved to the canvas centre.
  const numerics::Similarity2d inv = pose.inverse();
  numerics::Similarity2d f{stage.frame_radius * inv.a, stage.frame_radius * inv.b, stage.frame_radius * inv.t};
  f.t += Eigen::Vector2d(half_side, half_side);
  return f;
}

}  // namespace avateer::asm_core
