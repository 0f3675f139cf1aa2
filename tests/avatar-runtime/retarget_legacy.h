// The per-frame step of Algorithm 1 as it was before retarget() was split into named steps
// (algorithm1_retarget.cpp, 2026-12-25), kept verbatim so that a test can check the split version
// gives bit-identical poses on every real clip, compiled in the same binary (so by the same
// compiler, with the same rounding). Test-only; do not extend it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>

#include "avateer/avatar_runtime/retarget.h"
#include "retarget_extras.h"

namespace avateer::avatar::legacy {

// Where 1 + d_i . s_i falls below this (theta_i within about 0.08 degrees of 180), m_i is too
// short to give the axis: the half-turn about a stable axis is used instead.
constexpr float kAntiParallel = 1e-6f;
// An orientation whose columns are further than this from orthonormal is not a rotation: ignored.
constexpr float kOrientationTolerance = 1e-2f;

// The One Euro rotation filter as it was before it moved onto numerics/one_euro.h (retarget_extras.cpp,
// 2026-12-25), verbatim, so that the comparison covers the filter too.
struct OneEuroStep {
  float dt = 1.0f / 30.0f;
  float inv_dt = 30.0f;
  float two_pi_dt = 0;
  float alpha_derivative = 0;
};
// The smoothing factor of a first-order low-pass at `cutoff` Hz for a step dt:
// 1 / (1 + tau / dt) with tau = 1 / (2 pi cutoff), i.e. 2 pi cutoff dt / (2 pi cutoff dt + 1).
inline float alpha(float two_pi_dt, float cutoff) {
  const float x = two_pi_dt * cutoff;
  return x / (x + 1.0f);
}

inline OneEuroStep one_euro_step(float dt) {
  OneEuroStep s;
  s.dt = dt;
  s.inv_dt = 1.0f / dt;
  s.two_pi_dt = 2.0f * std::numbers::pi_v<float> * dt;
  s.alpha_derivative = alpha(s.two_pi_dt, kFilterDerivativeCutoff);
  return s;
}

inline Eigen::Quaternionf one_euro(const Eigen::Quaternionf& q, const OneEuroStep& step, float min_cutoff, float beta, Retargeter::OneEuro& state) {
  Eigen::Vector4f x = q.coeffs();
  if (!state.started) {
    state.value = x;
    state.derivative.setZero();
    state.started = true;
    return q;
  }
  if (x.dot(state.value) < 0) x = -x;  // q and -q are the same rotation: filter on one side
  const Eigen::Vector4f rate = (x - state.value) * step.inv_dt;
  state.derivative = step.alpha_derivative * rate + (1 - step.alpha_derivative) * state.derivative;
  const float a = alpha(step.two_pi_dt, min_cutoff + beta * state.derivative.norm());
  Eigen::Vector4f filtered = a * x + (1 - a) * state.value;
  const float n2 = filtered.squaredNorm();
  // Two aligned unit 4-vectors never average to zero; guard anyway, so that nothing is NaN.
  filtered = n2 > 1e-12f ? Eigen::Vector4f(filtered / std::sqrt(n2)) : x;
  state.value = filtered;
  Eigen::Quaternionf out;
  out.coeffs() = filtered;
  return out;
}

inline void one_euro_follow(const Eigen::Quaternionf& q, Retargeter::OneEuro& state) {
  Eigen::Vector4f x = q.coeffs();
  if (state.started && x.dot(state.value) < 0) x = -x;
  state.value = x;
  state.derivative.setZero();
  state.started = true;
}

constexpr int at(Joint j) { return static_cast<int>(j); }

// Camera space -> avatar space (retarget.h, "Spaces"): T = diag(-1, 1, -1), exactly.
inline Eigen::Vector3f to_avatar(const Eigen::Vector3f& v, bool face_viewer) { return face_viewer ? Eigen::Vector3f(-v.x(), v.y(), -v.z()) : v; }
inline Eigen::Matrix3f to_avatar(const Eigen::Matrix3f& r, bool face_viewer) {
  if (!face_viewer) return r;
  Eigen::Matrix3f t = r;
  t.row(0) = -t.row(0);
  t.row(2) = -t.row(2);
  return t;
}

inline bool is_rotation(const Eigen::Matrix3f& r) {
  if (!r.allFinite()) return false;
  if ((r.transpose() * r - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff() > kOrientationTolerance) return false;
  return r.determinant() > 0;
}

inline Eigen::Quaternionf to_quaternion(const Eigen::Matrix3f& r) {
  Eigen::Quaternionf q(r);
  q.normalize();
  return q;
}

// The tracked hip -> knee -> foot length, averaged over the sides seen; 0 when neither is.
inline float tracked_leg_length(const std::array<std::optional<Eigen::Vector3f>, kJointCount>& p) {
  float sum = 0;
  int sides = 0;
  for (const auto [hip, knee, foot] : {std::array{at(Joint::kLeftHip), at(Joint::kLeftKnee), at(Joint::kLeftFoot)},
                                       std::array{at(Joint::kRightHip), at(Joint::kRightKnee), at(Joint::kRightFoot)}}) {
    if (p[hip] && p[knee] && p[foot]) {
      sum += (*p[knee] - *p[hip]).norm() + (*p[foot] - *p[knee]).norm();
      ++sides;
    }
  }
  return sides > 0 ? sum / static_cast<float>(sides) : 0.0f;
}

// q_lo: the rotation by theta_i = acos(d_i . s_i) about m_i / |m_i|, m_i = d_i x s_i, which takes
// d onto s. theta_i is not formed: (1 + cos theta_i, m_i) = 2 cos(theta_i / 2) (cos(theta_i / 2),
// sin(theta_i / 2) m_i / |m_i|), so normalising that 4-vector gives q_lo (and the identity for
// d = s). `last_axis` (io): the bone's last m_i (unnormalised, |m_i| > 1e-3), zero before one;
// its direction, else `stable_axis`, is the axis of the half-turn when d = -s.
inline Eigen::Quaternionf bone_rotation(const Eigen::Vector3f& d, const Eigen::Vector3f& s, const Eigen::Vector3f& stable_axis,
                                        Eigen::Vector3f& last_axis) {
  const Eigen::Vector3f m = d.cross(s);  // m_i
  const float cos_theta = d.dot(s);      // cos theta_i
  if (1.0f + cos_theta > kAntiParallel) {
    Eigen::Quaternionf q_lo(1.0f + cos_theta, m.x(), m.y(), m.z());
    q_lo.normalize();
    if (m.squaredNorm() > 1e-6f) last_axis = m;  // |m_i| = sin theta_i > 1e-3: kept unnormalised
    return q_lo;
  }
  // Anti-parallel: the half-turn about an axis perpendicular to d (the last axis is: m_i is), then
  // the small rotation from -d onto s, well conditioned, so that q_lo d = s still holds exactly.
  const Eigen::Vector3f axis = last_axis.squaredNorm() > 0 ? Eigen::Vector3f(last_axis.normalized()) : stable_axis;
  const Eigen::Quaternionf half_turn(0.0f, axis.x(), axis.y(), axis.z());
  const Eigen::Vector3f m2 = (-d).cross(s);
  Eigen::Quaternionf rest(1.0f - cos_theta, m2.x(), m2.y(), m2.z());
  rest.normalize();
  Eigen::Quaternionf q_lo = rest * half_turn;
  q_lo.normalize();
  return q_lo;
}

class Retargeter {
 public:
  Retargeter(RetargetModel model, RetargetOptions options) : model_(std::move(model)), options_(options) {
    for (int j = 0; j < kJointCount; ++j) {
      const auto p = schema::joint_parent(static_cast<Joint>(j));
      parent_[j] = p ? at(*p) : -1;
    }
    cos_cone_ = std::cos(options_.cone_degrees * (std::numbers::pi_v<float> / 180.0f));
    sin_cone_ = std::sin(options_.cone_degrees * (std::numbers::pi_v<float> / 180.0f));
  }

  RetargetedPose retarget(const schema::SkeletonFrame& frame, double seconds) {
    RetargetedPose out;
    const RetargetModel& m = model_;
    const RetargetOptions& o = options_;

    // The filters' step.
    float dt = 1.0f / 30.0f;
    if (std::isfinite(seconds)) {
      if (has_last_seconds_) dt = static_cast<float>(std::clamp(seconds - last_seconds_, 1e-6, 1.0));
      last_seconds_ = seconds;
      has_last_seconds_ = true;
    }
    const OneEuroStep step = o.filter ? one_euro_step(dt) : OneEuroStep{};

    // The tracked positions P (and orientations) in avatar space; nullopt where not good.
    // The sensor orientations used (the root's; each bone's for the twist) stay in the frame, in
    // camera space: sensor[j] points at a good one, or is null.
    std::array<std::optional<Eigen::Vector3f>, kJointCount> p;
    std::array<const Eigen::Matrix3f*, kJointCount> sensor{};
    for (int j = 0; j < kJointCount; ++j) {
      const schema::JointSample& js = frame.joints[j];
      if (!(js.confidence >= o.min_confidence) || !js.position.allFinite()) continue;
      p[j] = to_avatar(js.position, o.face_viewer);
      if ((j == 0 || (o.twist && m.has_direction(j))) && js.orientation && is_rotation(*js.orientation)) {
        sensor[j] = &*js.orientation;
      }
    }
    // The twist of joint i from its sensor (in avatar space), or its last twist.
    auto twisted = [&](const Eigen::Quaternionf& base, int i) {
      if (!sensor[i]) return detail::apply_twist(base, m.rest_direction[i], nullptr, twist_[i]);
      const Eigen::Matrix3f r = to_avatar(*sensor[i], o.face_viewer);
      return detail::apply_twist(base, m.rest_direction[i], &r, twist_[i]);
    };

    // The root: G_root from the calibrated sensor orientation, else from the torso frame, else held.
    const Eigen::Vector3f& bind_torso = *m.rig.bind_positions[0];
    {
      const std::optional<Eigen::Matrix3f> f = torso_frame(p, m.torso_up);
      std::optional<Eigen::Quaternionf> g_root;
      if (sensor[0]) {
        const Eigen::Matrix3f r = to_avatar(*sensor[0], o.face_viewer);
        if (!root_sensor_offset_ && f) root_sensor_offset_ = f->transpose() * r;  // C = F(P_1)^T R_1
        if (root_sensor_offset_) g_root = to_quaternion(r * root_sensor_offset_->transpose() * m.bind_torso_frame.transpose());
      }
      if (!g_root && f) g_root = to_quaternion(*f * m.bind_torso_frame.transpose());  // F(P) F(B)^T
      Eigen::Quaternionf g;
      if (g_root) {
        g = o.filter ? one_euro(*g_root, step, o.filter_min_cutoff, o.filter_beta, filter_[0]) : *g_root;
        last_local_[0] = g;
      } else {
        g = last_local_[0];
        out.held[0] = true;
        if (o.filter) one_euro_follow(g, filter_[0]);
      }
      out.global[0] = g;
      out.local[0] = g;
      if (o.root_motion) {
        if (p[0]) {
          if (!first_torso_) {
            first_torso_ = p[0];
            const float tracked_legs = tracked_leg_length(p);
            const auto& up = p[at(m.torso_up)];
            const float tracked_spine = up ? (*up - *p[0]).norm() : 0.0f;
            if (m.leg_length > 0 && tracked_legs > 1e-3f) {
              root_scale_ = m.leg_length / tracked_legs;
            } else if (m.spine_length > 0 && tracked_spine > 1e-3f) {
              root_scale_ = m.spine_length / tracked_spine;
            } else {
              root_scale_ = 1;
            }
          }
          last_root_translation_ = root_scale_ * (*p[0] - *first_torso_);
        }
        out.root_translation = last_root_translation_;
      }
      out.positions[0] = bind_torso + out.root_translation;
    }

    // The bones, parents first (the DESIGN.md order is a topological order). u[i] = q_lo d_i, the
    // bone's retargeted direction (s_i itself unless filtered), for the cones and the re-chaining.
    std::array<Eigen::Vector3f, kJointCount> u;
    for (int i = 1; i < kJointCount; ++i) {
      const Eigen::Quaternionf& q_pa = out.global[parent_[i]];
      if (!m.has_joint(i)) {  // the avatar lacks it: it follows its parent
        out.global[i] = q_pa;
        continue;
      }
      const int c = m.tracked_child[i];
      if (!m.has_direction(i) || c < 0) {  // no tracked direction: local identity, or a tip's twist
        if (o.twist && m.has_direction(i)) {
          out.global[i] = twisted(q_pa, i);
          out.local[i] = twist_[i].rest_twist;  // q_pa^-1 (q_pa t) = t
        } else {
          out.global[i] = q_pa;
        }
        continue;
      }
      bool good = p[i] && p[c];
      Eigen::Vector3f bone = Eigen::Vector3f::Zero();
      float tracked_length = 0;
      if (good) {
        bone = *p[c] - *p[i];
        tracked_length = bone.norm();
        good = tracked_length > kMinTrackedBone;
      }
      if (!good) {  // hold the last good local rotation
        out.local[i] = last_local_[i];
        out.global[i] = (q_pa * last_local_[i]).normalized();
        u[i] = out.global[i] * m.rest_direction[i];
        out.held[i] = true;
        if (o.filter) one_euro_follow(out.global[i], filter_[i]);
        continue;
      }
      Eigen::Vector3f s_i = bone / tracked_length;
      if (o.cones) {
        const int a = m.bone_parent[i];
        const Eigen::Vector3f reference = (a >= 0 && m.has_direction(a)) ? u[a] : Eigen::Vector3f(out.global[0] * m.rest_direction[i]);
        s_i = detail::clamp_to_cone(s_i, reference, cos_cone_, sin_cone_);
      }
      Eigen::Quaternionf q_lo = bone_rotation(m.rest_direction[i], s_i, m.stable_axis[i], last_axis_[i]);
      if (o.twist) q_lo = twisted(q_lo, i);
      // q_lo d_i = s_i (the twist turns about s_i); the filter moves it.
      if (o.filter) {
        q_lo = one_euro(q_lo, step, o.filter_min_cutoff, o.filter_beta, filter_[i]);
        u[i] = q_lo * m.rest_direction[i];
      } else {
        u[i] = s_i;
      }
      out.global[i] = q_lo;
      const Eigen::Quaternionf q_i = q_pa.conjugate() * q_lo;  // q_i = (q_pa)^-1 q_lo (unit: both are)
      out.local[i] = q_i;
      last_local_[i] = q_i;
    }

    // Re-chaining from the root: X_c = X_i + L_i q_lo d_i (= u_i) along the bones; the joints hanging off
    // the root rigidly: X_j = X_torso + G_root (B_j - B_torso); absent joints on their parent.
    for (int j = 1; j < kJointCount; ++j) {
      if (!m.has_joint(j)) {
        out.positions[j] = out.positions[parent_[j]];
        continue;
      }
      const int a = m.bone_parent[j];
      if (a >= 0) {
        out.positions[j] = out.positions[a];
        if (m.has_direction(a)) out.positions[j] += m.bone_length[a] * u[a];
      } else {
        out.positions[j] = out.positions[0] + out.global[0] * (*m.rig.bind_positions[j] - bind_torso);
      }
    }
    return out;
  }

 private:
  using OneEuro = avatar::Retargeter::OneEuro;
  using Twist = avatar::Retargeter::Twist;
  RetargetModel model_;
  RetargetOptions options_;
  std::array<int, kJointCount> parent_{};
  float cos_cone_ = 1, sin_cone_ = 0;
  std::array<Eigen::Quaternionf, kJointCount> last_local_ = filled<Eigen::Quaternionf>(Eigen::Quaternionf::Identity());
  std::array<Eigen::Vector3f, kJointCount> last_axis_ = filled<Eigen::Vector3f>(Eigen::Vector3f::Zero());
  std::array<Twist, kJointCount> twist_{};
  std::array<OneEuro, kJointCount> filter_{};
  std::optional<Eigen::Vector3f> first_torso_;
  float root_scale_ = 1;
  Eigen::Vector3f last_root_translation_ = Eigen::Vector3f::Zero();
  std::optional<Eigen::Matrix3f> root_sensor_offset_;
  double last_seconds_ = 0;
  bool has_last_seconds_ = false;

  template <class T>
  static std::array<T, kJointCount> filled(const T& v) {
    std::array<T, kJointCount> a;
    a.fill(v);
    return a;
  }
};

}  // namespace avateer::avatar::legacy
