// avateer/render/mesh.h — the vertex data a Device uploads as a mesh.
//
// A MeshData is a plain value on the CPU: N vertices with a position each and, optionally, a
// normal, a texture coordinate, an RGBA colour and a skin (4 joints and 4 weights) each, plus a
// list of indices that groups them into primitives (triangles, lines or points). Device::create_mesh() copies it to the GPU; the
// MeshData can be dropped afterwards. Animated or morphed meshes keep N fixed and replace the
// positions (and normals, uvs, colours) with Device::update_positions() and friends.
//
// Conventions:
//   - positions are in model units, right-handed, +Y up (the template / glTF convention); the
//     Device never interprets them except through the matrices given to draw().
//   - triangles are counter-clockwise when seen from their front side (GL's default, used by
//     DrawParams::cull_back_faces and by compute_vertex_normals()).
//   - uvs follow glTF: u to the right, v DOWN, (0, 0) is the top-left corner of the image's
//     top-left pixel and (1, 1) the bottom-right corner of its bottom-right pixel, so a texture's
//     row 0 (cv::Mat's top row) is at v = 0. OBJ files store v up: their reader converts v' = 1 - v.
//   - colours are linear RGBA in [0, 1] (red first, unlike cv::Mat's BGR).
//   - a skin follows glTF's JOINTS_0 / WEIGHTS_0: vertex i is moved by up to 4 joints,
//     joints(i, k) indexing the bone matrices given to a skinned draw (DrawParams::bones) with
//     weight weights(i, k) >= 0. The skinned position is sum_k weights(i, k) * bones[joints(i, k)]
//     * (p, 1) (linear-blend skinning; program.h). The weights are used as given, not normalised:
//     glTF's exporters make each row sum to 1, and a row summing to s scales the vertex by s
//     toward the model origin. An unused slot has weight 0 (its joint, 0 by glTF's convention,
//     must still be a valid bone index: a draw checks every joint index, weighted or not).
//
//   MeshData quad;
//   quad.positions.resize(4, 3);
//   quad.positions << -1, -1, 0,   1, -1, 0,   1, 1, 0,   -1, 1, 0;
//   quad.indices = {0, 1, 2,  0, 2, 3};
//   if (Status s = validate_mesh(quad); !s) return s.error();
//
// Thread safety: plain values; the free functions are pure.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::render {

// Row-major so that each vertex's components are contiguous, as the GPU wants them.
using VertexPositions = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;       // N x 3
using VertexNormals = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;         // N x 3, unit
using VertexUvs = Eigen::Matrix<float, Eigen::Dynamic, 2, Eigen::RowMajor>;             // N x 2
using VertexColors = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;          // N x 4, RGBA
using VertexJoints = Eigen::Matrix<std::uint16_t, Eigen::Dynamic, 4, Eigen::RowMajor>;  // N x 4, bone indices
using VertexWeights = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;         // N x 4, >= 0

// How `indices` group vertices.
enum class Primitive {
  kTriangles,  // 3 indices per triangle
  kLines,      // 2 indices per segment (always 1 pixel wide)
  kPoints,     // 1 index per point (size set per draw)
};

const char* to_string(Primitive p);

// The most vertices one mesh may have (far above any face or avatar mesh we draw).
inline constexpr std::int64_t kMaxMeshVertices = std::int64_t{1} << 24;

struct MeshData {
  VertexPositions positions;  // N x 3; N >= 1
  VertexNormals normals;      // N x 3, or 0 rows for none (the Lambert program needs them)
  VertexUvs uvs;              // N x 2, or 0 rows for none (the textured program needs them)
  VertexColors colors;        // N x 4, or 0 rows for none (then every vertex is white)
  // The skin: both N x 4, or both 0 rows for none (the skinned programs need them; see above).
  VertexJoints joints;
  VertexWeights weights;
  // Each < N, a whole number of primitives. Empty means "the vertices in order": 0, 1, ..., N-1
  // (then N itself must be a whole number of primitives).
  std::vector<std::uint32_t> indices;
  Primitive primitive = Primitive::kTriangles;
};

// Checks the shapes above: N in [1, kMaxMeshVertices]; each optional attribute has 0 or N rows;
// joints and weights are both present or both absent; every value is finite and every weight
// >= 0; indices are in range and a whole number of primitives. Joint indices are not bounded
// here (any uint16 is valid data): a skinned draw checks them against its bones. Fails with
// kInvalid naming the field ("normals", "weights[3][1]", "indices[17]", ...) and the expected vs
// found value.
// `source` names the mesh in the error ("mesh" by default).
Status validate_mesh(const MeshData& mesh, const std::string& source = "mesh");

// Area-weighted vertex normals of a triangle mesh (counter-clockwise front faces): for each
// vertex, the normalised sum of the (unnormalised) cross products of the triangles using it.
// `indices` as in MeshData (3 per triangle, each < positions.rows()); a vertex in no triangle, or
// only in degenerate ones, gets (0, 0, 1). Requires valid indices (see validate_mesh()).
VertexNormals compute_vertex_normals(const VertexPositions& positions, const std::vector<std::uint32_t>& indices);

// A picture drawn flat (a photo behind an overlay, a HUD, a status bar): the unit square [0, 1]^2
// at z = 0, two triangles, with uvs = (x, y). Drawn with BuiltinProgram::kTextured and
//   mvp = orthographic(0, w, h, 0, -1, 1) * quad_to_rect(x, y, width, height)     (camera.h)
// (a y-down projection of a w x h viewport's pixels, edge coordinates), it shows the texture
// upright in the rectangle [x, x + width] x [y, y + height]: its top-left corner at (x, y).
MeshData unit_quad();
// The model matrix taking unit_quad() onto the rectangle [x, x + width] x [y, y + height] (a
// scale, then a translation, in x and y; z unchanged), in whatever units the projection after it
// expects.
Eigen::Matrix4f quad_to_rect(float x, float y, float width, float height);

}  // namespace avateer::render
