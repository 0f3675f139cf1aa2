// The blendshape generator's inner parts (auto_blendshapes.h), shared by its source files:
// auto_blendshapes_face.cpp (what the generator reads off a template: mesh graph, groups, openings,
// anchors; and the field primitives), auto_blendshapes_identity.cpp (anthropometric shapes and the
// caricature), auto_blendshapes_actions.cpp (FACS action units) and auto_blendshapes.cpp (the
// driver: mirroring, regions, manifest entries, the FAP controls).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::face::autoshape {

using Mask = std::vector<char>;        // N flags
using Field = Eigen::MatrixX3d;        // N x 3 displacements
using Weights1 = std::vector<double>;  // N scalars

// The face's own left (+X) and right; index 0 and 1 of the per-side arrays below.
enum class Side { kLeft = 0, kRight = 1 };
inline int index(Side s) { return s == Side::kLeft ? 0 : 1; }
inline double outward(Side s) { return s == Side::kLeft ? 1.0 : -1.0; }  // +x on the left
// "left_eye" <-> "right_eye"; other names unchanged.
std::string mirror_group_name(std::string_view name);
// Each group named for the face's left, and its mirror when it has one (a region on both sides).
std::vector<std::string> both_sides(std::initializer_list<std::string_view> left);

// An opening of the mesh (an eye, the mouth): its margin vertices above and below, each sorted by
// x, and its two ends (the corners where the margins meet), ends[0] at smaller x.
struct Opening {
  std::vector<int> upper, lower;
  Eigen::Vector3d ends[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  bool from_loop = false;  // found as a boundary loop of the mesh (else guessed from the groups)
};

// What the generator knows about a template: its graph, groups and anchors. Points are 3D
// positions on (or at vertices of) the neutral mesh.
struct Face {
  Eigen::MatrixX3d v;        // N x 3 neutral
  Eigen::MatrixX3d normals;  // N x 3 unit, area-weighted (zero when undefined)
  int n = 0;
  std::vector<std::vector<std::pair<int, double>>> edges;  // neighbour, edge length
  std::vector<std::vector<int>> rim;                       // neighbours along boundary edges (empty inside)
  std::map<std::string, Mask, std::less<>> groups;
  std::vector<int> mirror;  // a complete symmetry map, or empty
  double scale = 1;         // L: distance between the eye centres
  double x_mid = 0;         // the mid-plane x = x_mid
  Opening eye[2], mouth;
  Eigen::Vector3d eye_inner[2], eye_outer[2], eye_centre[2];
  Eigen::Vector3d brow_inner[2], brow_outer[2], brow_centre[2];
  Eigen::Vector3d mouth_corner[2];  // outer lip corners (iBUG 54 / 48)
  double mouth_width = 0;
  Eigen::Vector3d nasion, nose_tip, nose_base, nose_wing[2];
  Eigen::Vector3d chin, pogonion, gonion[2], cheekbone[2], jaw_pivot;

  const Mask& group(std::string_view name) const { return groups.find(name)->second; }
  Mask region(const std::vector<std::string>& names) const;
  Eigen::Vector3d at(int vertex) const { return v.row(vertex).transpose(); }
  // Graph distances (sums of edge lengths) from the nearest vertex of `sources`; paths stay
  // inside `within` when given (other vertices: infinity).
  Weights1 distance_from(const Mask& sources, const Mask* within = nullptr) const;
  // smoothstep(min(1, d_out / width)), d_out the distance to the nearest vertex outside
  // `region` (0 outside it; 1 everywhere when nothing is outside).
  Weights1 taper(const Mask& region, double width) const;
  // 1 on `margin`, falling to 0 at the edge of `group`: smoothstep(d_out / (d_out + d_margin)),
  // with d_margin measured inside the group; 0 outside the group.
  Weights1 margin_weight(const std::vector<int>& margin, const Mask& group) const;
};

// Reads a template (validated by the caller) into a Face. Fails naming the group that is
// missing, empty or misplaced.
Result<Face> read_face(const FaceTemplate& t);

// --- Field primitives ---
// (1 - (r / radius)^2)^3 for r < radius, else 0: smooth, compact.
double falloff(double r, double radius);
double smoothstep01(double t);
// d * falloff(|p - centre|, radius) with the vertical distance below the centre stretched by
// `below` (> 1: the field reaches less far down).
Field radial(const Face& f, const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& d, double below = 1);
// Per-vertex deltas given on the margin of an opening, interpolated along x (zero at the
// opening's ends) and extended over `group` with margin_weight.
Field extend_margin(const Face& f, const Opening& o, bool upper, const std::vector<Eigen::Vector3d>& deltas, const Mask& group);
// The point of an opening's upper or lower margin at x (linear along x between margin vertices
// and the ends).
Eigen::Vector3d margin_point(const Face& f, const Opening& o, bool upper, double x);
void scale_rows(Field& field, const Weights1& w);

// One generated shape family member. Sided shapes are built for the left and named name_L/_R.
struct Spec {
  std::string name;
  schema::BlendshapeGroup group = schema::BlendshapeGroup::kExpression;
  bool sided = false;
  std::vector<std::string> region;  // for the left side when sided
  std::function<Field(const Face&, Side)> build;
};

std::vector<Spec> anthropometric_specs();
Spec caricature_spec(int smoothing_passes);
std::vector<Spec> action_unit_specs();

}  // namespace avateer::face::autoshape
