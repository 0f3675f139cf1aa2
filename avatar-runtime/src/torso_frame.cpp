// The torso frame (retarget.h): left, up and forward axes of the upper body from the torso, the
// neck (or the head), the hips and the shoulders. Used for the root's rotation in Algorithm 1.
#include "avateer/avatar_runtime/retarget.h"

namespace avateer::avatar {
namespace {

// Below this length (metres) a difference of two joints is taken as coincident.
constexpr float kMinAxis = 1e-6f;

int at(Joint j) { return static_cast<int>(j); }

}  // namespace

std::optional<Eigen::Matrix3f> torso_frame(const std::array<std::optional<Eigen::Vector3f>, kJointCount>& p, Joint up_joint) {
  const auto& torso = p[at(Joint::kTorso)];
  const auto& neck = p[at(up_joint)];
  if (!torso || !neck) return std::nullopt;
  Eigen::Vector3f left = Eigen::Vector3f::Zero();
  bool any_pair = false;
  const auto& lh = p[at(Joint::kLeftHip)];
  const auto& rh = p[at(Joint::kRightHip)];
  const auto& ls = p[at(Joint::kLeftShoulder)];
  const auto& rs = p[at(Joint::kRightShoulder)];
  if (lh && rh) {
    left += *lh - *rh;
    any_pair = true;
  }
  if (ls && rs) {
    left += *ls - *rs;
    any_pair = true;
  }
  if (!any_pair) return std::nullopt;
  const float left_norm = left.norm();
  if (!(left_norm > kMinAxis)) return std::nullopt;  // also rejects NaN
  const Eigen::Vector3f x = left / left_norm;
  const Eigen::Vector3f up = *neck - *torso;
  const Eigen::Vector3f y_raw = up - up.dot(x) * x;
  const float y_norm = y_raw.norm();
  // Up parallel to left (or too short): a relative test, so that small skeletons still work.
  if (!(y_norm > kMinAxis) || !(y_norm > 1e-3f * up.norm())) return std::nullopt;
  Eigen::Matrix3f f;
  f.col(0) = x;
  f.col(1) = y_raw / y_norm;
  f.col(2) = f.col(0).cross(f.col(1));
  return f;
}

}  // namespace avateer::avatar
