#include "avateer/render/camera.h"
#include "avateer/data_schema/check.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace avateer::render {
namespace {

void check_clip_planes(const char* function, float z_near, float z_far) {
  AVATEER_CHECK(z_near > 0.0f && z_far > z_near && std::isfinite(z_far))
      << "render::" << function << ": need 0 < z_near < z_far, got z_near = " << z_near << ", z_far = " << z_far;
}

}  // namespace

Eigen::Matrix4f perspective(float fovy_radians, float aspect, float z_near, float z_far) {
  AVATEER_CHECK(fovy_radians > 0.0f && fovy_radians < std::numbers::pi_v<float> && aspect > 0.0f && std::isfinite(aspect))
      << "render::perspective: need fovy in (0, pi) and aspect > 0, got fovy = " << fovy_radians << ", aspect = " << aspect;
  check_clip_planes("perspective", z_near, z_far);
  const float f = 1.0f / std::tan(fovy_radians / 2.0f);
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (z_far + z_near) / (z_near - z_far);
  p(2, 3) = 2.0f * z_far * z_near / (z_near - z_far);
  p(3, 2) = -1.0f;
  return p;
}

Eigen::Matrix4f orthographic(float left, float right, float bottom, float top, float z_near, float z_far) {
  AVATEER_CHECK(left != right && bottom != top && z_near != z_far)
      << "render::orthographic: need left != right, bottom != top, z_near != z_far, got " << left << " " << right << " " << bottom << " " << top
      << " " << z_near << " " << z_far;
  Eigen::Matrix4f p = Eigen::Matrix4f::Identity();
  p(0, 0) = 2.0f / (right - left);
  p(1, 1) = 2.0f / (top - bottom);
  p(2, 2) = -2.0f / (z_far - z_near);
  p(0, 3) = -(right + left) / (right - left);
  p(1, 3) = -(top + bottom) / (top - bottom);
  p(2, 3) = -(z_far + z_near) / (z_far - z_near);
  return p;
}

Eigen::Matrix4f perspective_from_intrinsics(float fx, float fy, float cx, float cy, int width, int height, float z_near, float z_far) {
  AVATEER_CHECK(fx > 0.0f && fy > 0.0f && width > 0 && height > 0 && std::isfinite(cx) && std::isfinite(cy))
      << "render::perspective_from_intrinsics: need fx, fy > 0 and a positive size, got fx = " << fx << ", fy = " << fy << ", cx = " << cx
      << ", cy = " << cy << ", size = " << width << " x " << height;
  check_clip_planes("perspective_from_intrinsics", z_near, z_far);
  // Pixel (u, v) has its centre at GL window coordinates (u + 0.5, height - v - 0.5); solving the
  // viewport transform for NDC and multiplying by w = -Z gives the first two rows.
  const float w = static_cast<float>(width), h = static_cast<float>(height);
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = 2.0f * fx / w;
  p(0, 2) = 1.0f - (2.0f * cx + 1.0f) / w;
  p(1, 1) = 2.0f * fy / h;
  p(1, 2) = (2.0f * cy + 1.0f) / h - 1.0f;
  p(2, 2) = (z_far + z_near) / (z_near - z_far);
  p(2, 3) = 2.0f * z_far * z_near / (z_near - z_far);
  p(3, 2) = -1.0f;
  return p;
}

Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up) {
  const Eigen::Vector3f forward = target - eye;
  const Eigen::Vector3f side = forward.cross(up);
  AVATEER_CHECK(forward.norm() > 0.0f && side.norm() > 1e-6f * forward.norm() * up.norm())
      << "render::look_at: need eye != target and up not parallel to the view direction, got eye = (" << eye.transpose() << "), target = ("
      << target.transpose() << "), up = (" << up.transpose() << ")";
  const Eigen::Vector3f f = forward.normalized();
  const Eigen::Vector3f s = side.normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f v = Eigen::Matrix4f::Identity();
  v.block<1, 3>(0, 0) = s.transpose();
  v.block<1, 3>(1, 0) = u.transpose();
  v.block<1, 3>(2, 0) = -f.transpose();
  v(0, 3) = -s.dot(eye);
  v(1, 3) = -u.dot(eye);
  v(2, 3) = f.dot(eye);
  return v;
}

}  // namespace avateer::render
