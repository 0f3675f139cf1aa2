// The anthropometric (identity) shapes and the caricature (auto_blendshapes.h). Every magnitude is
// a fraction of L, the distance between the eye centres, or of a measured extent of the face.
#include <algorithm>
#include <cmath>

#include "auto_blendshapes_internal.h"
#include "avateer/blendshapes/semantic_groups.h"

namespace avateer::face::autoshape {
namespace {

using G = schema::BlendshapeGroup;
using V3 = Eigen::Vector3d;
constexpr Side kSides[] = {Side::kLeft, Side::kRight};

// Share of the face's half-width the sides move out by in face_width (at the ears; the centre
// stays and the eyes move a little: the move grows with the square of the distance from the midline).
constexpr double kFaceWidth = 0.08;
constexpr double kFaceHeight = 0.07;  // vertical stretch about the eye line
constexpr double kEyeSize = 0.15;     // scale of the eye region about its centre
constexpr double kTaper = 0.1;        // region edge taper width, in L

std::string s(std::string_view v) { return std::string(v); }

// The eye region of one side: the eye group and its lids; weight 1 at the lid margins.
Mask eye_region(const Face& f, Side side) {
  const auto name = [&](std::string_view g) { return side == Side::kLeft ? s(g) : mirror_group_name(g); };
  return f.region({name(groups::kLeftEye), name(groups::kLeftUpperLid), name(groups::kLeftLowerLid)});
}
Weights1 eye_weight(const Face& f, Side side) {
  const Opening& o = f.eye[index(side)];
  std::vector<int> margin = o.upper;
  margin.insert(margin.end(), o.lower.begin(), o.lower.end());
  return f.margin_weight(margin, eye_region(f, side));
}

// The lateral profile of the lips: 1 at the middle of the mouth, 0 at and beyond the corners.
double lip_profile(const Face& f, double x) {
  const double x0 = f.mouth_corner[1].x(), x1 = f.mouth_corner[0].x();
  const double t = (x - x0) / (x1 - x0);
  return t <= 0 || t >= 1 ? 0.0 : std::sqrt(std::sin(3.14159265358979323846 * t));
}

Field face_width(const Face& f, Side) {
  const Mask& face = f.group(groups::kFace);
  double half = 0;
  for (int i = 0; i < f.n; ++i) {
    if (face[i]) half = std::max(half, std::abs(f.v(i, 0) - f.x_mid));
  }
  Field d = Field::Zero(f.n, 3);
  for (int i = 0; i < f.n; ++i) {
    const double dx = f.v(i, 0) - f.x_mid, t = std::abs(dx) / half;
    d(i, 0) = kFaceWidth * half * t * t * (dx < 0 ? -1 : 1);
  }
  scale_rows(d, f.taper(face, kTaper * f.scale));
  return d;
}

Field face_height(const Face& f, Side) {
  const double eye_y = (f.eye_centre[0].y() + f.eye_centre[1].y()) / 2;
  Field d = Field::Zero(f.n, 3);
  for (int i = 0; i < f.n; ++i) d(i, 1) = kFaceHeight * (f.v(i, 1) - eye_y);
  scale_rows(d, f.taper(f.group(groups::kFace), kTaper * f.scale));
  return d;
}

// Moves each eye region by move(side, vertex) weighted by eye_weight.
template <class Move>
Field eyes(const Face& f, Move move) {
  Field d = Field::Zero(f.n, 3);
  for (Side side : kSides) {
    const Weights1 w = eye_weight(f, side);
    for (int i = 0; i < f.n; ++i) {
      if (w[i] > 0) d.row(i) += w[i] * move(side, i).transpose();
    }
  }
  return d;
}

Field eye_size(const Face& f, Side) {
  return eyes(f, [&](Side side, int i) {
    const V3 r = f.at(i) - f.eye_centre[index(side)];
    return V3(kEyeSize * r.x(), kEyeSize * r.y(), 0);
  });
}
Field eye_spacing(const Face& f, Side) {
  return eyes(f, [&](Side side, int) { return V3(outward(side) * 0.06 * f.scale, 0, 0); });
}
Field eye_height(const Face& f, Side) {
  return eyes(f, [&](Side, int) { return V3(0, 0.05 * f.scale, 0); });
}

Field nose_width(const Face& f, Side) {
  Field d = Field::Zero(f.n, 3);
  for (Side side : kSides) d += radial(f, f.nose_wing[index(side)], 0.35 * f.scale, V3(outward(side) * 0.06 * f.scale, 0, 0));
  scale_rows(d, f.taper(f.region(both_sides({groups::kNose, groups::kLeftCheek, groups::kUpperLip})), kTaper * f.scale));
  return d;
}
Field nose_length(const Face& f, Side) {
  Field d = radial(f, (f.nose_tip + f.nose_base) / 2, 0.5 * f.scale, V3(0, -0.07 * f.scale, 0.005 * f.scale));
  scale_rows(d, f.taper(f.region(both_sides({groups::kNose, groups::kUpperLip})), kTaper * f.scale));
  return d;
}
Field nose_bridge(const Face& f, Side) {
  Field d = radial(f, (f.nasion + f.nose_tip) / 2, 0.3 * f.scale, V3(0, 0, 0.06 * f.scale));
  scale_rows(d, f.taper(f.group(groups::kNose), 0.08 * f.scale));
  return d;
}

Field mouth_width(const Face& f, Side) {
  Field d = Field::Zero(f.n, 3);
  for (Side side : kSides) d += radial(f, f.mouth_corner[index(side)], 0.6 * f.mouth_width, V3(outward(side) * 0.07 * f.scale, 0, 0));
  scale_rows(d, f.taper(f.region(both_sides({groups::kMouth, groups::kUpperLip, groups::kLowerLip, groups::kLeftCheek})), 0.12 * f.scale));
  return d;
}
Field mouth_height(const Face& f, Side) {
  std::vector<int> margin = f.mouth.upper;
  margin.insert(margin.end(), f.mouth.lower.begin(), f.mouth.lower.end());
  const Weights1 w = f.margin_weight(margin, f.region(both_sides({groups::kMouth, groups::kUpperLip, groups::kLowerLip})));
  Field d = Field::Zero(f.n, 3);
  for (int i = 0; i < f.n; ++i) d(i, 1) = 0.05 * f.scale * w[i];
  return d;
}
// Fuller lips: the red of each lip swells away from the mouth line (most a tenth of L from the
// margin) and forward.
Field lip_thickness(const Face& f, Side) {
  Field d = Field::Zero(f.n, 3);
  for (bool upper : {true, false}) {
    const Mask& g = f.group(upper ? groups::kUpperLip : groups::kLowerLip);
    const std::vector<int>& margin = upper ? f.mouth.upper : f.mouth.lower;
    Mask src(f.n, 0);
    for (int i : margin) src[i] = 1;
    const Weights1 dm = f.distance_from(src, &g);
    const Weights1 w = f.margin_weight(margin, g);
    const double reach = 0.1 * f.scale, sign = upper ? 1 : -1;
    for (int i = 0; i < f.n; ++i) {
      if (w[i] <= 0) continue;
      const double p = lip_profile(f, f.v(i, 0)), u = dm[i] / reach;
      d.row(i) += p * f.scale * V3(0, sign * 0.05 * u * std::exp(1 - u) * w[i], 0.03 * w[i]).transpose();
    }
  }
  return d;
}

Field jaw_width(const Face& f, Side) {
  Field d = Field::Zero(f.n, 3);
  for (Side side : kSides) d += radial(f, f.gonion[index(side)], 0.7 * f.scale, V3(outward(side) * 0.06 * f.scale, 0, 0));
  scale_rows(d, f.taper(f.region(both_sides({groups::kJaw, groups::kChin, groups::kLeftCheek})), 0.12 * f.scale));
  return d;
}
Field brow_height(const Face& f, Side) {
  Field d = Field::Zero(f.n, 3);
  for (Side side : kSides) d += radial(f, f.brow_centre[index(side)], 0.65 * f.scale, V3(0, 0.05 * f.scale, 0), 1.8);
  scale_rows(d, f.taper(f.region(both_sides({groups::kLeftBrow, groups::kForehead, groups::kLeftUpperLid, groups::kLeftEye})), kTaper * f.scale));
  return d;
}
Field chin_length(const Face& f, Side) {
  Field d = radial(f, f.chin, 0.6 * f.scale, V3(0, -0.05 * f.scale, 0.01 * f.scale));
  scale_rows(d, f.taper(f.region(both_sides({groups::kChin, groups::kJaw})), 0.15 * f.scale));
  return d;
}

}  // namespace

std::vector<Spec> anthropometric_specs() {
  const G a = G::kAnthropometric;
  auto eyes_region = both_sides({groups::kLeftEye, groups::kLeftUpperLid, groups::kLeftLowerLid});
  return {
      {"face_width", a, false, {s(groups::kFace)}, face_width},
      {"face_height", a, false, {s(groups::kFace)}, face_height},
      {"eye_size", a, false, eyes_region, eye_size},
      {"eye_spacing", a, false, eyes_region, eye_spacing},
      {"eye_height", a, false, eyes_region, eye_height},
      {"nose_width", a, false, both_sides({groups::kNose, groups::kLeftCheek, groups::kUpperLip}), nose_width},
      {"nose_length", a, false, both_sides({groups::kNose, groups::kUpperLip}), nose_length},
      {"nose_bridge", a, false, {s(groups::kNose)}, nose_bridge},
      {"mouth_width", a, false, both_sides({groups::kMouth, groups::kUpperLip, groups::kLowerLip, groups::kLeftCheek}), mouth_width},
      {"mouth_height", a, false, both_sides({groups::kMouth, groups::kUpperLip, groups::kLowerLip}), mouth_height},
      {"lip_thickness", a, false, both_sides({groups::kUpperLip, groups::kLowerLip}), lip_thickness},
      {"jaw_width", a, false, both_sides({groups::kJaw, groups::kChin, groups::kLeftCheek}), jaw_width},
      {"brow_height", a, false, both_sides({groups::kLeftBrow, groups::kForehead, groups::kLeftUpperLid, groups::kLeftEye}), brow_height},
      {"chin_length", a, false, both_sides({groups::kChin, groups::kJaw}), chin_length},
  };
}

// The caricature: neutral minus its Taubin-smoothed self (lambda 0.5, mu -0.53 per pass; boundary
// vertices averaged over their boundary neighbours only, so the rim and the openings smooth along
// themselves), along each vertex's normal, tapered to zero at the edge of the face group.
Spec caricature_spec(int passes) {
  return {"caricature", G::kCaricature, false, {s(groups::kFace)}, [passes](const Face& f, Side) {
            constexpr double kLambda = 0.5, kMu = -0.53;
            Field p = f.v;
            auto step = [&](double factor) {
              Field next = p;
              for (int i = 0; i < f.n; ++i) {
                V3 sum = V3::Zero();
                int count = 0;
                if (!f.rim[i].empty()) {
                  for (int j : f.rim[i]) sum += p.row(j).transpose(), ++count;
                } else {
                  for (const auto& [j, len] : f.edges[i]) sum += p.row(j).transpose(), ++count;
                }
                if (count > 0) next.row(i) += factor * (sum / count - p.row(i).transpose()).transpose();
              }
              p = next;
            };
            for (int k = 0; k < passes; ++k) {
              step(kLambda);
              step(kMu);
            }
            // Only the deviation along the surface normal is shape; the smoothing also slides
            // vertices along the surface toward even spacing, which is not.
            Field d(f.n, 3);
            for (int i = 0; i < f.n; ++i) {
              const V3 nrm = f.normals.row(i).transpose();
              d.row(i) = (nrm.dot(f.at(i) - p.row(i).transpose()) * nrm).transpose();
            }
            scale_rows(d, f.taper(f.group(groups::kFace), kTaper * f.scale));
            return d;
          }};
}

}  // namespace avateer::face::autoshape
