// What "identity is not read as expression" is measured with, shared by the template-fit data test
// (template_fit_data_test.cpp) and bench/template_fit_bench.cpp: head angles from a pose, the
// mirror of a photo's 68 points, the gap between the fit of a photo and the fit of its mirror, and
// the weights that end at a bound.
//
// - Head angles: the pose's rotation (template -> camera; template +X the face's left, +Y up, +Z
//   toward the viewer) written R = Ry(yaw) Rx(pitch) Rz(roll), degrees. Mirroring the scene about
//   x = 0 (S = diag(-1, 1, 1)) gives S R S = Ry(-yaw) Rx(pitch) Rz(-roll): pitch is kept, yaw and
//   roll change sign.
// - The mirror of a photo: x -> W - 1 - x, and the points re-indexed by the iBUG mirror map, here
//   read from the template (ibug68[k] and ibug68[mirror(k)] are symmetry partners).
// - Identity weights: the anthropometric group. A shape's mirror partner is
//   schema::mirror_blendshape_name (X_L <-> X_R; a symmetric shape is its own partner).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/data_schema/names.h"
#include "avateer/data_schema/pose.h"

namespace avateer::face::fit_metrics {

struct Angles {
  double yaw = 0, pitch = 0, roll = 0;  // degrees
};

// R = Ry(yaw) Rx(pitch) Rz(roll): R(1,2) = -sin(pitch), R(0,2) / R(2,2) = tan(yaw), R(1,0) / R(1,1) = tan(roll).
inline Angles head_angles(const schema::Pose& pose) {
  const Eigen::Matrix3d r = pose.rotation.normalized().toRotationMatrix();
  constexpr double kDeg = 180.0 / M_PI;
  Angles a;
  a.pitch = std::asin(std::clamp(-r(1, 2), -1.0, 1.0)) * kDeg;
  a.yaw = std::atan2(r(0, 2), r(2, 2)) * kDeg;
  a.roll = std::atan2(r(1, 0), r(1, 1)) * kDeg;
  return a;
}

// map[k] = the iBUG index whose template vertex is the symmetry partner of ibug68[k]'s; -1 where
// the template has none.
inline std::vector<int> ibug68_mirror(const FaceTemplate& t) {
  std::vector<int> map(t.manifest.ibug68.size(), -1);
  for (std::size_t k = 0; k < map.size(); ++k) {
    const auto& partner = t.manifest.symmetry.at(static_cast<std::size_t>(t.manifest.ibug68[k]));
    if (!partner) continue;
    for (std::size_t m = 0; m < map.size(); ++m) {
      if (t.manifest.ibug68[m] == *partner) map[k] = static_cast<int>(m);
    }
  }
  return map;
}

// The 68 points of the mirrored image (width W): point k is the mirror of point map[k].
inline Eigen::MatrixX2d mirror_points68(const Eigen::MatrixX2d& p, int width, const std::vector<int>& map) {
  Eigen::MatrixX2d m(p.rows(), 2);
  for (Eigen::Index k = 0; k < p.rows(); ++k) {
    const Eigen::Index s = map[static_cast<std::size_t>(k)];
    m(k, 0) = (width - 1) - p(s, 0);
    m(k, 1) = p(s, 1);
  }
  return m;
}

// The group of each manifest shape.
inline std::map<std::string, schema::BlendshapeGroup> shape_groups(const FaceTemplate& t) {
  std::map<std::string, schema::BlendshapeGroup> g;
  for (const schema::BlendshapeInfo& b : t.manifest.blendshapes) g[b.name] = b.group;
  return g;
}

// The fit of a photo against the fit of its mirror.
struct MirrorGap {
  double pitch = 0;            // |pitch - pitch'|, degrees
  double yaw = 0;              // |yaw + yaw'|
  double roll = 0;             // |roll + roll'|
  double identity = 0;         // max over anthropometric shapes k of |w_k - w'_mirror(k)|
  double expression = 0;       // the same over expression shapes
  std::string identity_shape;  // where `identity` is reached
};

inline MirrorGap mirror_gap(const schema::Pose& a, const Weights& wa, const schema::Pose& b, const Weights& wb,
                            const std::map<std::string, schema::BlendshapeGroup>& groups) {
  const Angles x = head_angles(a), y = head_angles(b);
  MirrorGap g;
  g.pitch = std::abs(x.pitch - y.pitch);
  g.yaw = std::abs(x.yaw + y.yaw);
  g.roll = std::abs(x.roll + y.roll);
  const auto weight = [](const Weights& w, const std::string& name) {
    const auto it = w.find(name);
    return it == w.end() ? 0.0 : it->second;
  };
  for (const auto& [name, group] : groups) {
    const double d = std::abs(weight(wa, name) - weight(wb, schema::mirror_blendshape_name(name)));
    if (group == schema::BlendshapeGroup::kAnthropometric && d > g.identity) {
      g.identity = d;
      g.identity_shape = name;
    }
    if (group == schema::BlendshapeGroup::kExpression) g.expression = std::max(g.expression, d);
  }
  return g;
}

// Weights within kAtBound of a default bound (fit_sparse.h: default_bounds), by group and side.
inline constexpr double kAtBound = 1e-6;

struct BoundCount {
  long identity = 0, identity_at_bound = 0;      // anthropometric weights; at -1 or +1
  long expression = 0, expression_at_upper = 0;  // expression weights; at 1
  long expression_at_lower = 0;                  // at 0 (the unit off)
  void add(const Weights& w, const std::map<std::string, schema::BlendshapeGroup>& groups) {
    for (const auto& [name, value] : w) {
      const auto it = groups.find(name);
      if (it == groups.end()) continue;
      const WeightBounds b = default_bounds(it->second);
      const bool lower = std::abs(value - b.lower) <= kAtBound, upper = std::abs(value - b.upper) <= kAtBound;
      if (it->second == schema::BlendshapeGroup::kAnthropometric) {
        ++identity;
        identity_at_bound += lower || upper;
      } else if (it->second == schema::BlendshapeGroup::kExpression) {
        ++expression;
        expression_at_upper += upper;
        expression_at_lower += lower;
      }
    }
  }
  long weights() const { return identity + expression; }
  // Every bound of both groups, the expressions' 0 included.
  double fraction_all() const { return weights() ? double(identity_at_bound + expression_at_upper + expression_at_lower) / weights() : 0; }
  // The bounds that are not the prior's mean: +-1 for identity, 1 for expressions.
  double fraction_saturated() const { return weights() ? double(identity_at_bound + expression_at_upper) / weights() : 0; }
};

// Standard deviation (population, 1/n) of each shape's weight over fits, for the shapes of `group`.
inline std::map<std::string, double> weight_spread(const std::vector<Weights>& fits, const std::map<std::string, schema::BlendshapeGroup>& groups,
                                                   schema::BlendshapeGroup group) {
  std::map<std::string, double> out;
  if (fits.empty()) return out;
  for (const auto& [name, g] : groups) {
    if (g != group) continue;
    double sum = 0, sum2 = 0;
    for (const Weights& w : fits) {
      const auto it = w.find(name);
      const double v = it == w.end() ? 0.0 : it->second;
      sum += v;
      sum2 += v * v;
    }
    const double n = static_cast<double>(fits.size()), mean = sum / n;
    out[name] = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  }
  return out;
}

}  // namespace avateer::face::fit_metrics
