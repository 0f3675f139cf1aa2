// The parts of retargeting beyond the paper's Algorithm 1 (retarget.h, "Options beyond the
// paper"): twist from sensor orientations, cones, the One Euro rotation filter; and the small
// vector helpers they share with algorithm1_retarget.cpp. Private to avatar-runtime.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "avateer/avatar_runtime/retarget.h"

namespace avateer::avatar::detail {

// A unit vector perpendicular to the unit vector v: v x e, e the axis least aligned with v.
Eigen::Vector3f any_perpendicular(const Eigen::Vector3f& v);

// The twist option for one joint. `base` is the joint's global rotation before the twist (q_lo, or
// q_pa for a tip), `rest_axis` its rest direction d_i (unit), `sensor` its sensor orientation this
// frame (avatar space, a rotation) or null. Returns base * t, t a twist about d_i, so that
// base * t * d_i = base * d_i (the direction is kept). At the first frame with a sensor, t =
// identity and R_i,0^-1 base0 is kept; later t = the twist about d_i of
//   E = base^-1 R_i R_i,0^-1 base0
// (where the sensor's turn since then puts the bone, beyond base, in the bone's rest frame). Of a
// rotation matrix E with quaternion (w, v): (1 + tr E, skew(E)) = 4w (w, v), so its twist about d is
// normalise(1 + tr E, (skew(E) . d) d), no square root but the last; for a half-turn (w = 0) the
// twist is the half-turn about d when E's axis is nearer d than not, else the identity. Without a
// sensor, the last t.
Eigen::Quaternionf apply_twist(const Eigen::Quaternionf& base, const Eigen::Vector3f& rest_axis, const Eigen::Matrix3f* sensor,
                               Retargeter::Twist& state);

// s (unit) clamped to within the cone of half-angle acos(cos_cone) around r (unit): s itself when
// inside, else the direction at the cone's edge in the plane of r and s (for s = -r: towards
// any_perpendicular(r)).
Eigen::Vector3f clamp_to_cone(const Eigen::Vector3f& s, const Eigen::Vector3f& r, float cos_cone, float sin_cone);

// One step of the One Euro filter (numerics/one_euro.h) on a rotation: q sign-aligned to the
// previous value, filtered as a 4-vector with cutoff min_cutoff + beta |derivative| (Hz), renormalised. The first call returns
// q and starts the state.
Eigen::Quaternionf one_euro(const Eigen::Quaternionf& q, const numerics::OneEuroTimeStep<float>& step, float min_cutoff, float beta,
                            Retargeter::OneEuro& state);

// Makes the filter continue from q (a value shown without filtering: a held rotation), with a zero
// derivative.
void one_euro_follow(const Eigen::Quaternionf& q, Retargeter::OneEuro& state);

}  // namespace avateer::avatar::detail
