// avateer/gltf_io/document.h — a glTF 2.0 asset as plain avateer values: nodes, meshes with morph
// targets, skins, animations and scenes, linked by index.
//
// This is the part of glTF that avateer uses (geometry, morph targets, skinning, node hierarchy,
// keyframes, each material's base colour factor, and the root `extensions` object as raw JSON,
// e.g. VRM's humanoid). Textures, images, cameras, lights, the rest of a material, extensions
// below the root and extras other than `mesh.extras.targetNames` are not represented: a Document
// read from a file drops them, and a written file has none. Everything else survives a round trip
// exactly (see io.h).
//
// Conventions (glTF 2.0, kept as they are; nothing here converts axes or units):
// - Space: right-handed, +Y up, +Z forward (an asset faces +Z), units in metres.
// - Quaternions are stored as Eigen::Quaternionf; in the file they are [x, y, z, w].
// - Matrices are Eigen::Matrix4f acting on column vectors (p' = M p); in the file they are 16
//   numbers in column-major order.
// - A node's local transform is its `matrix` when set, otherwise T * R * S.
// - A skinned mesh node's own transform is ignored (glTF spec): the joints place its vertices.
//   See mesh_matrix() in geometry.h.
// - Morph target names come from `mesh.extras.targetNames` (the convention of Blender, three.js
//   and Babylon.js; glTF itself has no name field for targets).
// - Indices are 0-based everywhere; an absent index is std::nullopt, never -1.
// - Triangle lists only: strips and fans are converted to lists by the reader; points and lines
//   are refused (kUnsupported).
// - Extension values compare as text (the reader's normal form makes that exact for what it read).
//
//   Result<Document> doc = read_gltf("avatars/CesiumMan.glb");     // io.h
//   if (!doc) return doc.error();
//   const Primitive& p = doc->meshes[0].primitives[0];
//   std::cout << p.positions.rows() << " vertices, " << p.indices.size() / 3 << " triangles\n";
//
// Ownership and thread safety: plain values that own all their data; copies are independent.
// Concurrent reads of one Document are safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::gltf {

// Row-per-vertex matrices: row i belongs to vertex i.
using Vectors2 = Eigen::Matrix<float, Eigen::Dynamic, 2, Eigen::RowMajor>;         // N x 2
using Vectors3 = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;         // N x 3
using Vectors4 = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;         // N x 4
using Joints4 = Eigen::Matrix<std::uint16_t, Eigen::Dynamic, 4, Eigen::RowMajor>;  // N x 4

// One morph target of a primitive: per-vertex offsets added to the base attributes, scaled by
// the target's weight (see apply_morph_weights in geometry.h).
struct MorphTarget {
  Vectors3 position_deltas;               // N x 3, metres; zeros when the file's target has no POSITION
  std::optional<Vectors3> normal_deltas;  // N x 3, when the file's target has NORMAL
  // TANGENT deltas are not represented.
};

// One drawable part of a mesh: N vertices and T triangles.
struct Primitive {
  Vectors3 positions;                   // N x 3, metres, N >= 1 (POSITION)
  std::optional<Vectors3> normals;      // N x 3 (NORMAL)
  std::optional<Vectors2> uv0;          // N x 2 (TEXCOORD_0), glTF UV: origin top-left, v down
  std::optional<Joints4> joints0;       // N x 4 (JOINTS_0): indices into the skin's `joints`
  std::optional<Vectors4> weights0;     // N x 4 (WEIGHTS_0): present exactly when joints0 is
  std::vector<std::uint32_t> indices;   // 3T, 0-based vertex indices, counter-clockwise front faces
  std::vector<MorphTarget> targets;     // K, the same K for every primitive of the mesh
  std::optional<std::size_t> material;  // index into Document::materials
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;      // at least one
  std::vector<float> weights;             // K default morph weights (zeros when the file has none)
  std::vector<std::string> target_names;  // empty (the file has no extras.targetNames) or K names
};

struct Node {
  std::string name;
  std::optional<std::size_t> parent;                             // derived from `children`; see link_parents()
  std::vector<std::size_t> children;                             // node indices
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();         // metres
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();  // unit quaternion
  Eigen::Vector3f scale = Eigen::Vector3f::Ones();
  std::optional<Eigen::Matrix4f> matrix;  // when set, the local transform; TRS above is then unused
  std::optional<std::size_t> mesh;
  std::optional<std::size_t> skin;  // requires `mesh`; its primitives then need JOINTS_0
  std::vector<float> weights;       // morph weights overriding the mesh's, or empty
};

struct Skin {
  std::string name;
  std::vector<std::size_t> joints;                     // J node indices, J >= 1, no repeats
  std::vector<Eigen::Matrix4f> inverse_bind_matrices;  // J; identity where the file has none
  std::optional<std::size_t> skeleton;                 // the common root, when the file names one
};

enum class AnimationPath { kTranslation, kRotation, kScale, kWeights };
enum class Interpolation { kLinear, kStep, kCubicSpline };

// A keyframe track. K = times.size(); C = components per keyframe: 3 (translation, scale),
// 4 (rotation, x y z w) or the mesh's morph target count (weights).
struct AnimationSampler {
  std::vector<float> times;   // K seconds, finite, strictly increasing, K >= 1
  std::vector<float> values;  // K * C floats, keyframe-major; CUBICSPLINE: 3 * K * C, per keyframe
                              // in-tangent, value, out-tangent (the glTF layout)
  Interpolation interpolation = Interpolation::kLinear;
};

struct AnimationChannel {
  std::size_t sampler = 0;          // index into the animation's samplers
  std::optional<std::size_t> node;  // the animated node (absent: the channel animates nothing,
                                    // e.g. it targets an extension's object)
  AnimationPath path = AnimationPath::kTranslation;
};

struct Animation {
  std::string name;
  std::vector<AnimationChannel> channels;
  std::vector<AnimationSampler> samplers;
};

// A material reduced to its base colour factor (textures are not represented, so a textured
// material reads as its factor, usually white).
struct Material {
  std::string name;
  Eigen::Vector4f base_color = Eigen::Vector4f::Ones();  // pbrMetallicRoughness.baseColorFactor, linear RGBA
};

struct Scene {
  std::string name;
  std::vector<std::size_t> nodes;  // root nodes (nodes without a parent)
};

struct Document {
  std::vector<Node> nodes;
  std::vector<Mesh> meshes;
  std::vector<Skin> skins;
  std::vector<Animation> animations;
  std::vector<Scene> scenes;
  std::optional<std::size_t> scene;  // the default scene
  std::vector<Material> materials;
  // The root `extensions` object: extension name -> the JSON text of its value (an object), e.g.
  // extensions["VRMC_vrm"] = "{\"humanoid\":{...},...}". The reader writes it compactly in
  // tinygltf's normal form (keys sorted; nulls, empty arrays and empty objects dropped; integers
  // as 32-bit ints). The writer writes each value verbatim and lists the names in extensionsUsed.
  std::map<std::string, std::string> extensions;
};

// Exact equality (floats compared with ==; sizes compared first). Node::parent takes part.
bool operator==(const MorphTarget& a, const MorphTarget& b);
bool operator==(const Primitive& a, const Primitive& b);
bool operator==(const Mesh& a, const Mesh& b);
bool operator==(const Node& a, const Node& b);
bool operator==(const Skin& a, const Skin& b);
bool operator==(const AnimationSampler& a, const AnimationSampler& b);
bool operator==(const AnimationChannel& a, const AnimationChannel& b);
bool operator==(const Animation& a, const Animation& b);
bool operator==(const Scene& a, const Scene& b);
bool operator==(const Material& a, const Material& b);
bool operator==(const Document& a, const Document& b);

// The path of the first difference between a and b (e.g. "meshes[3].primitives[0].targets[1]
// .position_deltas: row 17 differs"), or nullopt when a == b. For tests and diagnostics.
std::optional<std::string> first_difference(const Document& a, const Document& b);

// The normal form of an extension value's JSON text (see Document::extensions): what the reader
// produces and validate() requires. For a Document built in code:
//   doc.extensions["VRMC_vrm"] = normal_extension_json(json_text).value();
// Fails (kParse) when `text` is not JSON, (kInvalid) when it is not an object.
Result<std::string> normal_extension_json(std::string_view text);

// Returns doc with every Node::parent set from the `children` lists (a node listed as a child of
// two nodes gets the first; validate() reports it).
Document link_parents(Document doc);

// Checks everything the reader guarantees and the writer needs. `source` names the document in
// the error. Fails (kInvalid) with the field path in glTF terms (e.g. "nodes[4].children[0]",
// "meshes[0].primitives[0].targets[2].POSITION", "skins[0].joints[3]") on:
// - an index out of range (children, mesh, skin, skeleton, joints, channel sampler/node, scenes);
// - a hierarchy that is not a forest (a node with two parents, a cycle), a `parent` that
//   disagrees with `children`, or a scene root that has a parent;
// - a primitive with no vertices or no triangles, an attribute or target whose row count differs
//   from the vertex count, joints0 without weights0 (or the reverse), an index count not a
//   multiple of 3, an index >= the vertex count, a non-finite float anywhere;
// - a mesh with no primitives; mesh weights / target names / per-primitive target counts that
//   disagree; node weights on a node without a mesh or of the wrong count;
// - a node with both a matrix and a non-default translation/rotation/scale;
// - a skin on a node without a mesh, a skinned mesh primitive without JOINTS_0, or a joint index
//   >= the skin's joint count;
// - a skin with no joints, a repeated joint, or an inverse bind matrix count != joint count;
// - an animation without samplers or channels; a sampler without keyframes or values, with times
//   not strictly increasing, or with a value count that is not K*C (3*K*C for CUBICSPLINE) for
//   the path a channel animates; a weights channel on a node whose mesh has no morph targets;
// - a primitive's material index out of range, a material base colour that is not finite;
// - an extension with an empty name, or whose text is not a JSON object in the normal form;
// - a name (node, mesh, target, skin, animation, scene, material, extension) that is not valid UTF-8.
Status validate(const Document& doc, const std::string& source);

}  // namespace avateer::gltf
