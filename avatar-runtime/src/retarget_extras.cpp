// Retargeting beyond the paper (retarget_extras.h): twist, cones, the One Euro rotation filter.
#include "retarget_extras.h"

#include <cmath>
#include <numbers>

namespace avateer::avatar::detail {

Eigen::Vector3f any_perpendicular(const Eigen::Vector3f& v) {
  const Eigen::Vector3f a = v.cwiseAbs();
  Eigen::Vector3f e = Eigen::Vector3f::Zero();
  if (a.x() <= a.y() && a.x() <= a.z()) {
    e.x() = 1;
  } else if (a.y() <= a.z()) {
    e.y() = 1;
  } else {
    e.z() = 1;
  }
  return v.cross(e).normalized();
}

Eigen::Quaternionf apply_twist(const Eigen::Quaternionf& base, const Eigen::Vector3f& rest_axis, const Eigen::Matrix3f* sensor,
                               Retargeter::Twist& state) {
  if (sensor) {
    const Eigen::Matrix3f b = base.toRotationMatrix();
    if (!state.started) {
      state.sensor0_inverse_base0 = sensor->transpose() * b;
      state.rest_twist = Eigen::Quaternionf::Identity();
      state.started = true;
    } else {
      const Eigen::Matrix3f e = b.transpose() * (*sensor * state.sensor0_inverse_base0);
      const float w4 = 1.0f + e.trace();                                                    // 4 w^2
      const Eigen::Vector3f skew(e(2, 1) - e(1, 2), e(0, 2) - e(2, 0), e(1, 0) - e(0, 1));  // 4 w v
      const float along = skew.dot(rest_axis);
      const float n2 = w4 * w4 + along * along;
      if (n2 > 1e-10f) {
        const float inv = 1.0f / std::sqrt(n2);
        state.rest_twist = Eigen::Quaternionf(w4 * inv, along * inv * rest_axis.x(), along * inv * rest_axis.y(), along * inv * rest_axis.z());
      } else {
        // A half-turn, E = 2 a a^T - I: d^T E d = 2 (a . d)^2 - 1.
        state.rest_twist =
            rest_axis.dot(e * rest_axis) > 0 ? Eigen::Quaternionf(0.0f, rest_axis.x(), rest_axis.y(), rest_axis.z()) : Eigen::Quaternionf::Identity();
      }
    }
  }
  return base * state.rest_twist;  // unit: both are
}

Eigen::Vector3f clamp_to_cone(const Eigen::Vector3f& s, const Eigen::Vector3f& r, float cos_cone, float sin_cone) {
  const float c = s.dot(r);
  if (c >= cos_cone) return s;
  Eigen::Vector3f perp = s - c * r;
  const float n = perp.norm();
  perp = n > 1e-6f ? Eigen::Vector3f(perp / n) : any_perpendicular(r);
  return (cos_cone * r + sin_cone * perp).normalized();
}

Eigen::Quaternionf one_euro(const Eigen::Quaternionf& q, const numerics::OneEuroTimeStep<float>& step, float min_cutoff, float beta,
                            Retargeter::OneEuro& state) {
  Eigen::Vector4f x = q.coeffs();
  if (!state.started) {
    state.value = x;
    state.derivative.setZero();
    state.started = true;
    return q;
  }
  if (x.dot(state.value) < 0) x = -x;  // q and -q are the same rotation: filter on one side
  Eigen::Vector4f filtered = numerics::one_euro_update(x, state.value, state.derivative, step, min_cutoff, beta);
  const float n2 = filtered.squaredNorm();
  // Two aligned unit 4-vectors never average to zero; guard anyway, so that nothing is NaN.
  filtered = n2 > 1e-12f ? Eigen::Vector4f(filtered / std::sqrt(n2)) : x;
  state.value = filtered;
  Eigen::Quaternionf out;
  out.coeffs() = filtered;
  return out;
}

void one_euro_follow(const Eigen::Quaternionf& q, Retargeter::OneEuro& state) {
  Eigen::Vector4f x = q.coeffs();
  if (state.started && x.dot(state.value) < 0) x = -x;
  state.value = x;
  state.derivative.setZero();
  state.started = true;
}

}  // namespace avateer::avatar::detail
