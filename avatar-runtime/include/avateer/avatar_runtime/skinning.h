// avateer/avatar_runtime/skinning.h — the CPU reference of linear blend skinning (LBS), the
// ground truth that render's GLSL skinning is compared with.
//
// For vertex v of a part (avatar.h), with morph weights b (K) and joint matrices M (per joint of
// the part's skin, AvatarPose::joint_matrices[skin], i.e. world[joint] * inverseBind):
//   morphs first:  p = positions(v) + sum_k b_k * target_deltas[k](v)          (k = 0 .. K-1)
//   then skinning: p' = sum_i w_i * (M_{j_i} * (p, 1))                         (i = 0 .. 3)
// in float, the sum accumulated from i = 0 to 3 starting at zero, each M * (p, 1) a 4x4 times
// column-vector product; w_i = weights(v, i), j_i = joints(v, i). Normals the same way with the
// 3x3 linear parts A of the matrices: n' = normalise(sum_i w_i * (A_{j_i} * n)), n = the normal
// plus its morphed deltas (no inverse transpose: exact for rotations and uniform scale, which is
// what avateer's rigs have; a zero result stays zero). A rigid part (weights (1, 0, 0, 0)) is
// skinned by the single matrix world[node] (part_joint_matrices in avatar.h).
//
//   AvatarPose pose = pose_avatar(avatar, retargeted);
//   gltf::Vectors3 p = skin_positions(part, part_joint_matrices(pose, part));       // N x 3, world
//   skin_positions(part, matrices, weights, std::span<float>(buffer.data(), 3 * n));  // no allocation
//
// Preconditions (programmer errors, checked; the call aborts printing the values): every joint
// index below joint_matrices.size(); morph_weights empty (no morphs) or of size K; an output span
// of exactly 3N floats. Thread safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <span>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/gltf_io/document.h"

namespace avateer::avatar {

// Skinned positions, N x 3 (world space when M are world * inverseBind).
gltf::Vectors3 skin_positions(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights = {});
// Skinned unit normals, N x 3.
gltf::Vectors3 skin_normals(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights = {});

// The same into `out` (3N floats, x y z per vertex; e.g. a row-major gltf::Vectors3's data()),
// allocating nothing.
void skin_positions(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights,
                    std::span<float> out);
void skin_normals(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights,
                  std::span<float> out);

}  // namespace avateer::avatar
