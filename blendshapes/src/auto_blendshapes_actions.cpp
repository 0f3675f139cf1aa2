// The FACS action unit shapes (auto_blendshapes.h): brows, lids, cheeks, nose, lips and jaw.
// One-sided shapes are built for the given side (the driver mirrors _L into _R when it can);
// symmetric ones act on both sides. Magnitudes are fractions of L (the eye-centre distance) or of
// the mouth width W, or of the local lid gap.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "auto_blendshapes_internal.h"
#include "avateer/blendshapes/semantic_groups.h"

namespace avateer::face::autoshape {
namespace {

using G = schema::BlendshapeGroup;
using V3 = Eigen::Vector3d;
constexpr Side kSides[] = {Side::kLeft, Side::kRight};
constexpr double kPi = 3.14159265358979323846;

// Lids: where a closing lid's margin stands in front of the straight line between the margins
// (the cornea bulges), as a share of the gap.
constexpr double kCorneaBulge = 0.15;
constexpr double kBlinkMeet = 0.25;  // AU45: the lids meet a quarter of the way up the gap
constexpr double kClosedMeet = 0.2;  // AU43: relaxed, a little lower
// On a mesh closed over the eye (no hole), the closed lids stop this share of the gap apart, so the
// triangles across the eye are flattened but keep their orientation.
constexpr double kMembraneGap = 0.1;
constexpr double kRoom = 0.5;           // a compressing margin moves at most this share of its distance to the group's edge
constexpr double kJawDrop = 0.10;       // AU26, radians about the jaw pivot (the chin comes down about 0.18 L)
constexpr double kMouthStretch = 0.22;  // AU27, radians (the chin comes down about 0.4 L)
constexpr int kHarmonicSweeps = 4000;   // Gauss-Seidel sweeps for the jaw weight (converges far sooner)

std::string s(std::string_view v) { return std::string(v); }
std::string named(std::string_view left, Side side) { return side == Side::kLeft ? s(left) : mirror_group_name(left); }
std::vector<std::string> named(std::initializer_list<std::string_view> left, Side side) {
  std::vector<std::string> out;
  for (std::string_view g : left) out.push_back(named(g, side));
  return out;
}

double lip_profile(const Face& f, double x) {
  const double x0 = f.mouth_corner[1].x(), x1 = f.mouth_corner[0].x();
  const double t = (x - x0) / (x1 - x0);
  return t <= 0 || t >= 1 ? 0.0 : std::sqrt(std::sin(kPi * t));
}

Field tapered(const Face& f, Field d, const std::vector<std::string>& region, double width) {
  scale_rows(d, f.taper(f.region(region), width * f.scale));
  return d;
}

// --- Brows: a radial move at a point of the brow, reaching less far down (into the lids) ---
const std::initializer_list<std::string_view> kBrowRegion = {groups::kLeftBrow, groups::kForehead, groups::kLeftUpperLid, groups::kLeftEye};

// A one-sided move fades out across the midline: 1 from 0.15 L on its own side, 0 from 0.1 L
// on the other.
Weights1 own_side(const Face& f, Side side) {
  Weights1 w(f.n);
  for (int i = 0; i < f.n; ++i) w[i] = smoothstep01((outward(side) * (f.v(i, 0) - f.x_mid) + 0.1 * f.scale) / (0.25 * f.scale));
  return w;
}

Field brow(const Face& f, Side side, const V3& at, const V3& move, double radius) {
  Field d = tapered(f, radial(f, at, radius * f.scale, move * f.scale, 1.6), named(kBrowRegion, side), 0.2);
  scale_rows(d, own_side(f, side));
  return d;
}
Field au1(const Face& f, Side side) {
  const int k = index(side);
  return brow(f, side, f.brow_inner[k], V3(-outward(side) * 0.01, 0.085, 0), 0.55);
}
Field au2(const Face& f, Side side) {
  const int k = index(side);
  return brow(f, side, f.brow_outer[k], V3(outward(side) * 0.015, 0.085, 0), 0.55);
}
Field au4(const Face& f, Side side) {
  const int k = index(side);
  const V3 at = f.brow_inner[k] + 0.3 * (f.brow_outer[k] - f.brow_inner[k]);
  return brow(f, side, at, V3(-outward(side) * 0.06, -0.075, 0.01), 0.6);
}

// --- Lids ---
// Moves one eye's lid margins and extends the moves over the lid groups. With `meet` set, the
// margins close: both go to the point `meet` of the way up from the lower margin to the upper one
// at their x (rising to half way at the corners), pushed forward by kCorneaBulge x the gap. Otherwise the upper margin moves up by
// up x gap and the lower by low x gap (negative: down); a margin moving into its own lid is held
// to kRoom of its distance to the lid group's edge.
Field lids(const Face& f, Side side, double up, double low, double meet = -1) {
  const Opening& o = f.eye[index(side)];
  const Mask& ug = f.group(named(groups::kLeftUpperLid, side));
  const Mask& lg = f.group(named(groups::kLeftLowerLid, side));
  auto room = [&](const Mask& g) {
    Mask outside(f.n, 0);
    for (int i = 0; i < f.n; ++i) outside[i] = !g[i];
    return f.distance_from(outside);
  };
  const Weights1 room_up = room(ug), room_low = room(lg);
  const double apart = o.from_loop ? 0.0 : kMembraneGap / 2;
  std::vector<V3> du, dl;
  // Toward the corners the meeting line rises to the middle of the gap, so it runs smoothly into
  // the corners (which stay where they are).
  const double x0 = o.ends[0].x(), x1 = o.ends[1].x();
  auto meet_at = [&](double x) {
    const double t = std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
    return meet + (0.5 - meet) * (1 - std::sin(kPi * t));
  };
  for (int i : o.upper) {
    const V3 p = f.at(i), q = margin_point(f, o, false, p.x());
    const double gap = std::max(0.0, p.y() - q.y());
    if (meet >= 0) {
      du.push_back(q + meet_at(p.x()) * (p - q) + V3(0, apart * gap, kCorneaBulge * gap) - p);
    } else {
      V3 d(0, up * gap, -0.15 * std::abs(up) * gap);
      if (up > 0 && d.norm() > kRoom * room_up[i]) d *= kRoom * room_up[i] / d.norm();
      du.push_back(d);
    }
  }
  for (int i : o.lower) {
    const V3 p = f.at(i), q = margin_point(f, o, true, p.x());
    const double gap = std::max(0.0, q.y() - p.y());
    if (meet >= 0) {
      dl.push_back(meet_at(p.x()) * (q - p) + V3(0, -apart * gap, kCorneaBulge * gap));
    } else {
      V3 d(0, low * gap, 0);
      if (low < 0 && d.norm() > kRoom * room_low[i]) d *= kRoom * room_low[i] / d.norm();
      dl.push_back(d);
    }
  }
  return extend_margin(f, o, true, du, ug) + extend_margin(f, o, false, dl, lg);
}
Field au5(const Face& f, Side side) { return lids(f, side, 0.3, 0); }
Field au7(const Face& f, Side side) { return lids(f, side, -0.1, 0.3); }
Field au45(const Face& f, Side side) { return lids(f, side, 0, 0, kBlinkMeet); }
Field au43(const Face& f, Side) { return lids(f, Side::kLeft, 0, 0, kClosedMeet) + lids(f, Side::kRight, 0, 0, kClosedMeet); }

// AU6: the cheek rises under the eye and pushes the lower lid up.
Field au6(const Face& f, Side side) {
  const int k = index(side);
  Field d = tapered(f, radial(f, f.cheekbone[k], 0.5 * f.scale, f.scale * V3(outward(side) * 0.01, 0.07, 0.025)),
                    named({groups::kLeftCheek, groups::kLeftLowerLid, groups::kLeftEye}, side), 0.1);
  return d + lids(f, side, 0, 0.15);
}

// --- Nose and lips ---
Field au9(const Face& f, Side) {
  Field d = radial(f, f.nose_tip, 0.35 * f.scale, f.scale * V3(0, 0.025, 0));
  for (Side side : kSides) d += radial(f, f.nose_wing[index(side)], 0.3 * f.scale, f.scale * V3(0, 0.06, 0.01));
  return tapered(f, d, {s(groups::kNose), s(groups::kUpperLip)}, 0.1);
}

// Moves the lip margins by move(x) (times the lip profile) and extends them over their lips.
template <class Move>
Field lip_margins(const Face& f, bool upper, Move move) {
  const std::vector<int>& m = upper ? f.mouth.upper : f.mouth.lower;
  std::vector<V3> d;
  for (int i : m) d.push_back(lip_profile(f, f.v(i, 0)) * move(i));
  return extend_margin(f, f.mouth, upper, d, f.group(upper ? groups::kUpperLip : groups::kLowerLip));
}
Field au10(const Face& f, Side) {
  return lip_margins(f, true, [&](int) -> V3 { return V3(0, 0.07, 0.015) * f.scale; });
}
Field au25(const Face& f, Side) {
  return lip_margins(f, true, [&](int) -> V3 { return V3(0, 0.035, 0) * f.scale; }) +
         lip_margins(f, false, [&](int) -> V3 { return V3(0, -0.045, 0) * f.scale; });
}
Field au17(const Face& f, Side) {
  Field d =
      tapered(f, radial(f, f.pogonion, 0.55 * f.scale, f.scale * V3(0, 0.06, 0.02)), {s(groups::kChin), s(groups::kJaw), s(groups::kLowerLip)}, 0.1);
  return d + lip_margins(f, false, [&](int) -> V3 { return V3(0, 0, 0.035) * f.scale; });
}
// AU23: the red of the lips narrows toward the mouth line and rolls back; the corners draw in.
Field au23(const Face& f, Side) {
  Field d = Field::Zero(f.n, 3);
  for (bool upper : {true, false}) {
    const Mask& g = f.group(upper ? groups::kUpperLip : groups::kLowerLip);
    const std::vector<int>& margin = upper ? f.mouth.upper : f.mouth.lower;
    Mask src(f.n, 0);
    for (int i : margin) src[i] = 1;
    const Weights1 dm = f.distance_from(src, &g), w = f.margin_weight(margin, g);
    for (int i = 0; i < f.n; ++i) {
      if (w[i] <= 0) continue;
      const double p = lip_profile(f, f.v(i, 0)), u = dm[i] / (0.1 * f.scale);
      d.row(i) += p * f.scale * V3(0, (upper ? -1 : 1) * 0.03 * u * std::exp(1 - u) * w[i], -0.02 * w[i]).transpose();
    }
  }
  Field corners = Field::Zero(f.n, 3);
  for (Side side : kSides) corners += radial(f, f.mouth_corner[index(side)], 0.4 * f.mouth_width, f.scale * V3(-outward(side) * 0.04, 0, 0));
  return d + tapered(f, corners, both_sides({groups::kMouth, groups::kUpperLip, groups::kLowerLip}), 0.1);
}

// --- Lip corners: a radial move at the outer corner, smaller than the mouth so the other corner stays ---
Field corner(const Face& f, Side side, const V3& move, double radius_w) {
  return tapered(f, radial(f, f.mouth_corner[index(side)], radius_w * f.mouth_width, move * f.scale),
                 named({groups::kMouth, groups::kUpperLip, groups::kLowerLip, groups::kLeftCheek}, side), 0.12);
}
Field au12(const Face& f, Side side) { return corner(f, side, V3(outward(side) * 0.10, 0.12, -0.05), 0.7); }
Field au14(const Face& f, Side side) { return corner(f, side, V3(outward(side) * 0.02, 0.015, -0.07), 0.5); }
Field au15(const Face& f, Side side) { return corner(f, side, V3(outward(side) * 0.03, -0.10, -0.01), 0.7); }
Field au20(const Face& f, Side side) { return corner(f, side, V3(outward(side) * 0.13, -0.03, -0.04), 0.8); }

// --- Jaw: a rotation about the left-right axis through the jaw joints, over the jaw group ---
// The jaw's weight: harmonic over the jaw group (each free vertex the mean of its neighbours,
// weighted by inverse edge length), 0 on the vertices outside the group and 1 on its core (the
// vertices at least `width` L from them). Edges across the mouth (between the upper and lower lip
// margins, on a mesh closed over the mouth) are left out, so the lower lip is free to follow the
// jaw; near the corners of the mouth, where the lips stay joined, the weight rises like the square
// root of the distance, which opens the mouth in a rounded shape.
Weights1 jaw_weight(const Face& f, double width) {
  const Mask& jaw = f.group(groups::kJaw);
  Mask upper(f.n, 0), lower(f.n, 0);
  for (int i : f.mouth.upper) upper[i] = 1;
  for (int i : f.mouth.lower) lower[i] = 1;
  auto across = [&](int a, int b) { return (upper[a] && lower[b]) || (lower[a] && upper[b]); };
  // Distances to the outside over the cut graph; the core is pinned at 1.
  const double inf = std::numeric_limits<double>::infinity();
  Weights1 d(f.n, inf);
  for (int i = 0; i < f.n; ++i) {
    if (!jaw[i]) d[i] = 0;
  }
  for (bool changed = true; changed;) {  // Bellman-Ford sweeps: the graph is small
    changed = false;
    for (int i = 0; i < f.n; ++i) {
      for (const auto& [j, len] : f.edges[i]) {
        if (!across(i, j) && d[j] + len < d[i]) {
          d[i] = d[j] + len;
          changed = true;
        }
      }
    }
  }
  Weights1 w(f.n, 0.0);
  std::vector<int> free;
  for (int i = 0; i < f.n; ++i) {
    if (!jaw[i]) continue;
    if (d[i] >= width * f.scale) {
      w[i] = 1;
    } else {
      free.push_back(i);
      w[i] = d[i] / (width * f.scale);
    }
  }
  for (int sweep = 0; sweep < kHarmonicSweeps; ++sweep) {  // Gauss-Seidel
    double change = 0;
    for (int i : free) {
      double sum = 0, total = 0;
      for (const auto& [j, len] : f.edges[i]) {
        if (across(i, j)) continue;
        sum += w[j] / len;
        total += 1 / len;
      }
      if (total <= 0) continue;
      const double next = sum / total;
      change = std::max(change, std::abs(next - w[i]));
      w[i] = next;
    }
    if (change < 1e-12) break;
  }
  return w;
}

Field jaw_rotation(const Face& f, double angle, double width) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, V3::UnitX()).toRotationMatrix();
  Field d(f.n, 3);
  for (int i = 0; i < f.n; ++i) {
    const V3 p = f.at(i);
    d.row(i) = (r * (p - f.jaw_pivot) + f.jaw_pivot - p).transpose();
  }
  scale_rows(d, jaw_weight(f, width));
  return d;
}
Field au26(const Face& f, Side) { return jaw_rotation(f, kJawDrop, 0.12); }
Field au27(const Face& f, Side) {
  Field corners = Field::Zero(f.n, 3);
  for (Side side : kSides) corners += radial(f, f.mouth_corner[index(side)], 0.5 * f.mouth_width, f.scale * V3(-outward(side) * 0.05, -0.02, 0));
  return jaw_rotation(f, kMouthStretch, 0.25) + lip_margins(f, true, [&](int) -> V3 { return V3(0, 0.03, 0) * f.scale; }) +
         tapered(f, corners, both_sides({groups::kMouth, groups::kUpperLip, groups::kLowerLip, groups::kLeftCheek}), 0.12);
}

}  // namespace

std::vector<Spec> action_unit_specs() {
  const G e = G::kExpression;
  const auto brows = std::vector<std::string>(kBrowRegion.begin(), kBrowRegion.end());
  const std::vector<std::string> eye = {s(groups::kLeftUpperLid), s(groups::kLeftLowerLid), s(groups::kLeftEye)};
  const std::vector<std::string> corner_region = {s(groups::kMouth), s(groups::kUpperLip), s(groups::kLowerLip), s(groups::kLeftCheek)};
  const std::vector<std::string> lips = {s(groups::kMouth), s(groups::kUpperLip), s(groups::kLowerLip)};
  return {
      {"AU1", e, true, brows, au1},
      {"AU2", e, true, brows, au2},
      {"AU4", e, true, brows, au4},
      {"AU5", e, true, eye, au5},
      {"AU6", e, true, {s(groups::kLeftCheek), s(groups::kLeftLowerLid), s(groups::kLeftEye)}, au6},
      {"AU7", e, true, eye, au7},
      {"AU9", e, false, {s(groups::kNose), s(groups::kUpperLip)}, au9},
      {"AU10", e, false, {s(groups::kUpperLip), s(groups::kMouth)}, au10},
      {"AU12", e, true, corner_region, au12},
      {"AU14", e, true, corner_region, au14},
      {"AU15", e, true, corner_region, au15},
      {"AU17", e, false, {s(groups::kChin), s(groups::kJaw), s(groups::kLowerLip)}, au17},
      {"AU20", e, true, corner_region, au20},
      {"AU23", e, false, lips, au23},
      {"AU25", e, false, lips, au25},
      {"AU26", e, false, {s(groups::kJaw), s(groups::kLowerLip), s(groups::kChin), s(groups::kMouth)}, au26},
      {"AU27", e, false, both_sides({groups::kJaw, groups::kLowerLip, groups::kChin, groups::kMouth, groups::kUpperLip, groups::kLeftCheek}), au27},
      {"AU43", e, false, both_sides({groups::kLeftUpperLid, groups::kLeftLowerLid, groups::kLeftEye}), au43},
      {"AU45", e, true, eye, au45},
  };
}

}  // namespace avateer::face::autoshape
