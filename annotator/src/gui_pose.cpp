#include "gui_pose.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace avateer::annotator::gui {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d on_sphere(const Eigen::Vector2d& centre, double radius, const Eigen::Vector2d& p) {
  Eigen::Vector3d v((p.x() - centre.x()) / radius, -(p.y() - centre.y()) / radius, 0.0);
  const double d2 = v.x() * v.x() + v.y() * v.y();
  if (d2 <= 1.0) {
    v.z() = std::sqrt(1.0 - d2);
  } else {
    v /= std::sqrt(d2);  // outside the ball: on its rim (rotation about the view axis)
  }
  return v;
}

Eigen::Vector3d camera_of(const schema::Pose& pose, const Eigen::Vector3d& p) { return pose.scale * (pose.rotation * p) + pose.translation; }

}  // namespace

Eigen::Quaterniond arcball(const Eigen::Vector2d& centre, double radius, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  if (!(radius > 0)) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond::FromTwoVectors(on_sphere(centre, radius, from), on_sphere(centre, radius, to)).normalized();
}

schema::Pose rotate_about(const schema::Pose& pose, const Eigen::Quaterniond& q, const Eigen::Vector3d& pivot) {
  schema::Pose out = pose;
  const Eigen::Vector3d c = camera_of(pose, pivot);
  out.rotation = (q * pose.rotation).normalized();
  out.translation = c - pose.scale * (out.rotation * pivot);
  return out;
}

schema::Pose translate_in_image(const schema::Pose& pose, const schema::Camera& camera, const Eigen::Vector3d& pivot,
                                const Eigen::Vector2d& delta_px) {
  schema::Pose out = pose;
  const double per_px = camera.model == schema::CameraModel::kPinhole ? -camera_of(pose, pivot).z() / camera.focal_px : 1.0 / camera.focal_px;
  out.translation.x() += delta_px.x() * per_px;
  out.translation.y() -= delta_px.y() * per_px;
  return out;
}

schema::Pose scale_about(const schema::Pose& pose, double factor, const Eigen::Vector3d& pivot) {
  schema::Pose out = pose;
  if (!(factor > 0) || !std::isfinite(factor)) return out;
  const Eigen::Vector3d c = camera_of(pose, pivot);
  out.scale = pose.scale * factor;
  out.translation = c - out.scale * (pose.rotation * pivot);
  return out;
}

Euler euler_of(const Eigen::Quaterniond& q) {
  // R = Ry(yaw) Rx(pitch) Rz(roll). Solved directly, with pitch in [-90, 90].
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  Euler e;
  e.pitch = std::asin(std::clamp(-r(1, 2), -1.0, 1.0)) / kDeg;
  e.yaw = std::atan2(r(0, 2), r(2, 2)) / kDeg;
  e.roll = std::atan2(r(1, 0), r(1, 1)) / kDeg;
  return e;
}

Eigen::Quaterniond rotation_of(const Euler& e) {
  return (Eigen::AngleAxisd(e.yaw * kDeg, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(e.pitch * kDeg, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(e.roll * kDeg, Eigen::Vector3d::UnitZ()))
      .normalized();
}

}  // namespace avateer::annotator::gui
