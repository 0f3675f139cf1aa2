// avateer/avatar_runtime/avatar.h — a skinned glTF 2.0 or VRM avatar, ready to be posed by
// Algorithm 1 (retarget.h) and skinned (skinning.h).
//
//   Result<Avatar> a = load_avatar("avatars/CesiumMan.glb", {.bone_map = "bone-maps/CesiumMan.json"});
//   if (!a) return a.error();                       // names the file and the glTF field
//   Retargeter r(prepare_retarget(retarget_rig(*a)).value());
//   AvatarPose pose = pose_avatar(*a, r.retarget(frame, t));
//   for (const SkinnedPart& part : a->parts)
//     draw(part, skin_positions(part, part_joint_matrices(pose, part)));   // skinning.h
//
// Bone maps (which avatar node is which of the 17 joints). One rule decides for the whole avatar,
// the first that applies:
//   1. AvatarOptions::bone_map, a JSON file (docs/avatar/bone-map.md; the repo's bone-maps/ has
//      CesiumMan, RobotExpressive and Kenney's character-female-a). It is complete: a joint it
//      does not name is unmapped;
//   2. the VRM humanoid extension (VRM 0.x "VRM".humanoid.humanBones, VRM 1.0
//      "VRMC_vrm".humanoid.humanBones): hips -> torso, neck, head, leftShoulder -> left collar,
//      leftUpperArm -> left shoulder, leftLowerArm -> left elbow, leftHand -> left wrist,
//      leftUpperLeg -> left hip, leftLowerLeg -> left knee, leftFoot -> left foot, and right;
//   3. node names of common rigs, among the skins' joints (Mixamo "mixamorig:LeftArm", Unity/VRM
//      "LeftUpperArm", VRoid "J_Bip_L_UpperArm", Blender "upper_arm.L", Unreal "upperarm_l",
//      RobotExpressive "UpperArmL", Kenney "arm-left"), case and separator insensitive; of several
//      nodes matching one joint, the shallowest wins (rig_names.cpp has the table).
// Joints no rule maps are listed in Avatar::unmapped (the renderer prints them).
//
// Spaces: glTF's, metres (as the file says: RobotExpressive is about 4 units tall), +Y up, the
// avatar facing +Z, its left at +X. VRM 0.x models face -Z: the loader adds a root node turning
// the scene by 180 degrees about +Y, so every Avatar faces +Z. "Bind" here means the document's
// default pose (every node's TRS as in the file): bind_world are those world matrices. A file
// whose inverse bind matrices were taken in another pose (CesiumMan: its Z_UP root; RobotExpressive:
// exported posed) skins its bind vertices with world * inverseBind != identity; the skinned bind
// pose is what a glTF viewer shows. A skinned mesh node's own transform is ignored (the glTF spec).
//
// Skin weights are normalised with the L1 norm (the paper) at load: negative weights become 0,
// each row is divided by its sum; a row summing to 0 gives the vertex wholly to the skin's joint 0.
//
// The chin anchor (where the live face attaches): a rigid transform, at bind the translation
// head-bone origin + chin offset (metres, in the avatar's axes) with the identity rotation; posed,
// it moves and turns with the head bone (AvatarPose::chin_anchor).
//
// Failure: load_avatar returns an Error naming the file and the field (gltf-io's errors for the
// glTF itself; "nodes" for an avatar without a skinned mesh; the bone-map file and "joints.<joint>"
// for a node the file lacks; "extensions.VRM..." for a malformed VRM humanoid).
//
// Thread safety: an Avatar is a plain value; pose_avatar and retarget_rig are pure functions of
// their arguments and may run concurrently on one Avatar.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/avatar_runtime/retarget.h"
#include "avateer/data_schema/result.h"
#include "avateer/gltf_io/document.h"

namespace avateer::avatar {

// Default chin offset from the head bone's origin, metres, in the avatar's axes (+Y up, +Z
// forward): a little below and in front of a head bone at the skull base on a human-sized rig.
inline const Eigen::Vector3f kDefaultChinOffset{0.0f, -0.02f, 0.08f};

// A bone map as written in a bone-map file (docs/avatar/bone-map.md).
struct BoneMap {
  std::array<std::optional<std::string>, kJointCount> nodes{};  // node name per joint, DESIGN.md order
  std::optional<Eigen::Vector3f> chin_offset;                   // metres, avatar axes, from the head bone
  // Expression weight name (FaceFrame::weights, e.g. "AU26") -> the avatar's morph target name:
  // the target's weight is gain * the expression's weight (summed over the expressions naming
  // the target), clamped to [0, 1]; see expression_weights().
  struct Expression {
    std::string weight;
    std::string target;
    float gain = 1.0f;
    bool operator==(const Expression&) const = default;
  };
  std::vector<Expression> expressions;
  bool operator==(const BoneMap&) const = default;
};

// Reads a bone-map JSON file. Fails with kIo (unreadable), kTooLarge (over 1 MiB), kParse (not
// JSON), kVersion ("version" not 1), kInvalid naming the key ("joints.left_elbw": unknown joint,
// "joints.neck": not a string or empty, or the node of another joint too; "chin_offset": not 3
// finite numbers; "expressions[2].gain": not a finite number; an unknown top-level key).
Result<BoneMap> read_bone_map(const std::filesystem::path& path);
// The same from text; `source` names it in errors.
Result<BoneMap> parse_bone_map(std::string_view json_text, const std::string& source);

struct AvatarOptions {
  std::optional<std::filesystem::path> bone_map;  // rule 1; overrides the VRM and name rules
};

// One drawable piece: a primitive of a skinned (or rigid) mesh node, N vertices.
struct SkinnedPart {
  std::size_t node = 0;  // the glTF node drawing it
  std::size_t mesh = 0, primitive = 0;
  // The skin; nullopt: a rigid part, placed by its node's world matrix (AvatarPose::world[node]).
  std::optional<std::size_t> skin;
  gltf::Vectors3 positions;  // N x 3, the file's POSITION (the skin's or the node's mesh space)
  gltf::Vectors3 normals;    // N x 3, the file's NORMAL, or area-weighted face normals when it
                             // has none (+Z for a vertex on no proper triangle)
  std::optional<gltf::Vectors2> uv0;
  gltf::Joints4 joints;                              // N x 4, indices into the skin's joints (zeros for a rigid part)
  gltf::Vectors4 weights;                            // N x 4, each row >= 0 and summing to 1 (L1); a rigid part has
                                                     // (1, 0, 0, 0): it is skinned by the one matrix world[node]
  std::vector<std::uint32_t> indices;                // 3T, counter-clockwise front faces
  std::vector<std::string> target_names;             // K: the mesh's extras.targetNames, or "0", "1", ...
  std::vector<gltf::Vectors3> target_deltas;         // K x (N x 3) position deltas
  std::vector<gltf::Vectors3> target_normal_deltas;  // K x (N x 3), zeros where the file has none;
                                                     // empty when no target has normal deltas
  std::vector<float> default_weights;                // K, the file's morph weights (node's, else mesh's)
  // The material's base colour factor (linear RGBA), white without a material. Textures are not
  // loaded, so a textured material (CesiumMan, Kenney) reads as its factor, usually white.
  Eigen::Vector4f base_color = Eigen::Vector4f::Ones();
  int zero_weight_vertices = 0;  // rows that summed to 0 in the file (given to joint 0)
};

// Which rule made the bone map (see the top of this file).
enum class BoneMapRule { kFile, kVrm0, kVrm1, kNames };

struct Avatar {
  std::string source;                                                 // the path, for errors and the HUD
  gltf::Document document;                                            // as read (plus the turn node of a VRM 0.x model)
  std::vector<SkinnedPart> parts;                                     // every mesh node of the default scene, node order
  std::array<std::optional<std::size_t>, kJointCount> joint_nodes{};  // node per joint
  std::vector<std::string> unmapped;                                  // joint names (schema::joint_name) no rule mapped
  BoneMapRule rule = BoneMapRule::kNames;
  bool turned = false;                                            // a VRM 0.x model, turned to face +Z
  std::vector<Eigen::Matrix4f> bind_world;                        // per node, the bind pose's world matrices
  std::vector<std::vector<Eigen::Matrix4f>> bind_joint_matrices;  // per skin: bind_world[joint] * inverseBind
  std::optional<std::size_t> head_node;
  Eigen::Matrix4f chin_anchor_bind = Eigen::Matrix4f::Identity();  // world, bind pose, rigid
  Eigen::Vector3f chin_offset = kDefaultChinOffset;                // metres, avatar axes
  std::vector<BoneMap::Expression> expressions;                    // targets exist in some part
  Eigen::AlignedBox3f bind_bounds;                                 // of every part's skinned (or placed) bind vertices

  // What pose_avatar walks (derived at load; see pose_avatar).
  std::vector<std::size_t> pose_order;              // every node once, each after the node it follows
  std::vector<std::optional<std::size_t>> follows;  // per node: its glTF parent, or for a limb
                                                    // joint re-hung on its 17-joint parent, that node
  std::vector<int> node_joint;                      // per node: the joint mapped to it, or -1
  std::optional<std::size_t> root_node;             // moved by root_translation: the deepest node that
                                                    // is an ancestor (or self) of every mapped node
};

// Loads a .glb / .gltf / .vrm file (see the top of this file for the rules and failures).
Result<Avatar> load_avatar(const std::filesystem::path& path, const AvatarOptions& options = {});

// The bind pose at the 17 joints, for prepare_retarget(): bind world positions of the mapped
// joints' nodes, and bind_tips for each mapped joint none of whose 17-joint descendants is mapped
// (wrists, feet, the head, Kenney's arms and legs): the centroid of the bind vertices (skinned, or
// placed for rigid parts) whose largest weight belongs to that joint's node or to one of its
// descendants not below another mapped node; nullopt when there are none.
RetargetRig retarget_rig(const Avatar& avatar);

// The avatar posed. world = motion * bind_world per node, where motion is a rigid transform.
struct AvatarPose {
  std::vector<Eigen::Matrix4f> world;                         // per node
  std::vector<Eigen::Matrix4f> motion;                        // per node, rigid: world * bind_world^-1
  std::vector<std::vector<Eigen::Matrix4f>> joint_matrices;   // per skin: world[joint] * inverseBind
  Eigen::Matrix4f chin_anchor = Eigen::Matrix4f::Identity();  // world, rigid
};

// Applies a retargeted pose. Walking the nodes in pose_order:
// - a node mapped to joint j gets the world linear part R(global[j]) * A_bind (A: the 3x3 part of
//   bind_world, scale included), and its origin goes where the node it follows carries it (its
//   bind local translation); so a bone from j's node to a node below it (only unmapped nodes in
//   between) points along global[j] * (its bind direction);
// - an unmapped node keeps its bind local transform;
// - root_node also moves by pose.root_translation (world space);
// - `head_rotation`, when given, replaces global[head] (a face's head pose);
// - a limb joint (elbow, wrist, knee, foot) whose node is not below its 17-joint parent's node
//   (RobotExpressive's IK feet hang from its root bone) follows that parent's node instead, as
//   if it hung from it.
// Quaternions are normalised; a zero or non-finite one counts as the identity. The bind pose
// (identity rotations, no root translation) gives bind_world and bind_joint_matrices exactly.
AvatarPose pose_avatar(const Avatar& avatar, const RetargetedPose& pose, const std::optional<Eigen::Quaternionf>& head_rotation = std::nullopt);
// The same into `out`, reusing its storage (no allocation once `out` has the avatar's sizes).
void pose_avatar(const Avatar& avatar, const RetargetedPose& pose, const std::optional<Eigen::Quaternionf>& head_rotation, AvatarPose& out);
AvatarPose bind_pose(const Avatar& avatar);

// The matrices that skin `part` in `pose`: joint_matrices[*part.skin], or for a rigid part the one
// matrix world[part.node]. A view into `pose`.
std::span<const Eigen::Matrix4f> part_joint_matrices(const AvatarPose& pose, const SkinnedPart& part);

// The avatar's morph weights for one part (K) from a face's named expression weights (Avatar::
// expressions): default_weights, except that each target some expression names gets
// clamp(sum of gain * weight over the expressions naming it whose weight is present, 0, 1).
std::vector<float> expression_weights(const Avatar& avatar, const SkinnedPart& part, std::span<const schema::NamedWeight> weights);

}  // namespace avateer::avatar
