// Shared between the avatar sources (avatar_loader, bone_map, rig_names, vrm_humanoid,
// pose_avatar): how each bone-map rule finds the joints' nodes. Internal to avatar-runtime.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "avateer/avatar_runtime/avatar.h"

namespace avateer::avatar::detail {

using JointNodes = std::array<std::optional<std::size_t>, kJointCount>;

inline const char* name_of(int joint) { return schema::joint_name(static_cast<Joint>(joint)); }

// Rule 1: the bone map's node names resolved in doc. Fails (kInvalid, source = the bone-map file,
// field "joints.<joint>") on a name no node has, or one that several nodes have and not exactly
// one of them is a skin joint; ("expressions[k].target") on a target no mesh has.
Result<JointNodes> joints_from_bone_map(const BoneMap& map, const gltf::Document& doc, const std::string& map_source,
                                        const std::string& avatar_source);

// Rule 2: the VRM humanoid. kNone when the document has neither extension.
enum class VrmVersion { kNone, k0, k1 };
VrmVersion vrm_version(const gltf::Document& doc);
// Fails (kInvalid, source = the avatar file, field "extensions.VRM.humanoid.humanBones[3].node"
// or "extensions.VRMC_vrm.humanoid.humanBones.leftHand.node") on a malformed humanoid or a node
// index out of range. Bones other than the 22 the 17 joints use (fingers, chest, eyes) are ignored.
Result<JointNodes> joints_from_vrm(const gltf::Document& doc, const std::string& source);

// Rule 3: node names of common rigs, among the skins' joints.
JointNodes joints_from_names(const gltf::Document& doc);

// The part of load_avatar that prepares posing: pose_order, follows, node_joint, root_node (from
// joint_nodes and the document), and bind_joint_matrices.
void prepare_posing(Avatar& avatar);

}  // namespace avateer::avatar::detail
