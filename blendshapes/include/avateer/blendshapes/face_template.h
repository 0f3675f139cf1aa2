// avateer/blendshapes/face_template.h — the face template: a face mesh whose every vertex is a
// landmark, with its morph targets and its manifest.
//
// A FaceTemplate is a plain value: N neutral vertices, the triangles over them, texture
// coordinates, one morph target per mesh blendshape, and the manifest (data-schema's
// TemplateManifest: id, groups, symmetry map, 68-point correspondence, chin anchor, and the
// blendshape list with groups and regions). Vertex i is landmark i in annotations, ASM models and
// FaceFrames, and avatar-face vertex i.
//
// Conventions (tests: tests/blendshapes/face_template_test.cpp):
// - Template space: right-handed, +X the viewer's right (the face's own left), +Y up, +Z out of
//   the face toward the viewer. Units: manifest.units.
// - Triangles are counter-clockwise seen from outside the face (from +Z for the front).
// - Texture coordinates: u to the right, v UP, (0, 0) the bottom-left of the image (OpenGL / OBJ).
//   glTF's (v down) are converted at load and save. This matches the paper's Algorithm 2, whose
//   texture coordinate of an image point is (x / W, 1 - y / H).
// - Blendshape weights are by name. A shape whose manifest entry has a `combination` (the MPEG-4
//   FAPs) has no morph target of its own: its weight is spread over the shapes it combines.
//
//   FaceTemplate t = ...;                                   // template_io.h, default_template.h
//   Eigen::MatrixX3d v = evaluate_shape(t, {{"AU26", 0.5}, {"AU12_L", 0.3}});
//
// Thread safety: values and pure functions.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/template_manifest.h"

namespace avateer::face {

// Blendshape name -> weight (the annotation's `weights`).
using Weights = std::map<std::string, double>;

struct Morph {
  std::string name;         // a manifest blendshape without `combination`
  Eigen::MatrixX3d deltas;  // N x 3, template units, added at weight 1
  bool operator==(const Morph& o) const { return name == o.name && deltas.rows() == o.deltas.rows() && deltas == o.deltas; }
};

struct FaceTemplate {
  schema::TemplateManifest manifest;
  Eigen::MatrixX3d neutral;       // N x 3
  Eigen::MatrixX3i triangles;     // F x 3 vertex indices
  Eigen::MatrixX2d uvs;           // U x 2 texture coordinates (v up)
  Eigen::MatrixX3i uv_triangles;  // F x 3 indices into uvs, corner for corner with `triangles`
  std::vector<Morph> morphs;

  int vertex_count() const { return static_cast<int>(neutral.rows()); }
  const Morph* find_morph(std::string_view name) const;
  bool operator==(const FaceTemplate& o) const;
};

// Checks the template is consistent: manifest valid and N = manifest.vertex_count, triangles and
// uv_triangles in range, finite values, every morph N x 3 and named in the manifest, every
// manifest blendshape without a combination has a morph. Errors name the field.
Status validate(const FaceTemplate& t);

// Weights over morph targets only: combinations expanded (w_part += w_control * weight), names
// the template does not know refused (kInvalid, naming the weight).
Result<Weights> expand_weights(const FaceTemplate& t, const Weights& weights);

// neutral + sum_k w_k deltas_k + offsets. `weights` may name combinations; unknown names fail.
Result<Eigen::MatrixX3d> evaluate_shape(const FaceTemplate& t, const Weights& weights, const std::vector<schema::VertexOffset>& offsets = {});

// Per-vertex texture coordinates, when each vertex has one (fails naming the first vertex whose
// corners disagree by more than `tolerance`).
Result<Eigen::MatrixX2d> per_vertex_uvs(const FaceTemplate& t, double tolerance = 1e-9);

}  // namespace avateer::face
