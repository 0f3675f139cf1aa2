// avateer/gltf_io/geometry.h — what a Document's numbers mean: node transforms, skinned-mesh
// placement, joint matrices, and morph targets applied with weights.
//
// glTF conventions (see document.h): right-handed, +Y up, metres; matrices act on column vectors;
// a node's local matrix is `matrix` or T * R * S; a node's world matrix is its parent's world
// matrix times its local matrix; a skinned mesh node's own transform is ignored, its vertices
// are placed by the joints alone.
//
//   auto world = world_matrices(doc).value();                 // one per node
//   const Node& n = doc.nodes[i];
//   auto verts = apply_morph_weights(doc.meshes[*n.mesh].primitives[0], morph_weights(doc, i));
//   Eigen::Matrix4f to_world = mesh_matrix(doc, world, i);   // identity for a skinned node
//
// Thread safety: pure functions of their arguments.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/gltf_io/document.h"

namespace avateer::gltf {

// The node's local transform: `matrix` when set, otherwise T * R * S (scale first, then rotation,
// then translation). The rotation quaternion is normalized first.
Eigen::Matrix4f local_matrix(const Node& node);

// World (global) matrices, one per node, in node order: world[i] = world[parent] * local(i),
// with a root's world matrix equal to its local one. Follows `children` (not `parent`).
// Fails (kInvalid, field "nodes[i].children[k]") on an index out of range, a node with two
// parents, or a cycle.
Result<std::vector<Eigen::Matrix4f>> world_matrices(const Document& doc);

// The matrix that takes node `node`'s mesh vertices to world space: world[node], except for a
// skinned node (mesh and skin both set), whose own transform is ignored (glTF spec): identity.
// Requires node < doc.nodes.size() and world.size() == doc.nodes.size() (aborts otherwise).
Eigen::Matrix4f mesh_matrix(const Document& doc, const std::vector<Eigen::Matrix4f>& world, std::size_t node);

// Skinning matrices of skin `skin`: joint_matrix[j] = world[joints[j]] * inverse_bind_matrices[j].
// Linear blend skinning then gives v' = sum_k weights0(v, k) * joint_matrix[joints0(v, k)] * v.
// At the bind pose they are identities. Fails (kInvalid) when `skin` or a joint is out of range,
// world has the wrong size, or the inverse bind matrix count differs from the joint count.
Result<std::vector<Eigen::Matrix4f>> joint_matrices(const Document& doc, const std::vector<Eigen::Matrix4f>& world, std::size_t skin);

// The morph weights node `node` uses: its own `weights` when not empty, else its mesh's default
// `weights`; empty for a node without a mesh. Requires node < doc.nodes.size() (aborts otherwise).
std::vector<float> morph_weights(const Document& doc, std::size_t node);

// The primitive's positions with morph targets applied: positions + sum_k weights[k] *
// targets[k].position_deltas (N x 3, metres). Zero weights give the base positions exactly.
// Fails (kInvalid, field "weights") when weights.size() != primitive.targets.size(), or
// (field "targets[k].position_deltas") when a target's row count differs from the vertex count.
Result<Vectors3> apply_morph_weights(const Primitive& primitive, const std::vector<float>& weights);

// The same for normals: normals + sum_k weights[k] * normal_deltas[k] (targets without normal
// deltas add nothing), each row renormalized to unit length (a zero row stays zero).
// Fails as apply_morph_weights does, and (field "normals") when the primitive has no normals.
Result<Vectors3> apply_morph_weights_to_normals(const Primitive& primitive, const std::vector<float>& weights);

}  // namespace avateer::gltf
