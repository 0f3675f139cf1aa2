// avateer/avatar_runtime/skeleton.h — the 17-joint skeleton every body source produces
// (schema::SkeletonFrame, data_schema/wire.h), and the helpers that every source shares: the
// joint map (which source joint feeds each of the 17), collars for sources without them, the
// left/right mirror, and the validity check.
//
// The skeleton (DESIGN.md, paper Fig. 3), in traversal order:
//   0 torso (root)  1 neck  2 head
//   3 left_collar  4 left_shoulder  5 left_elbow  6 left_wrist
//   7 right_collar 8 right_shoulder 9 right_elbow 10 right_wrist
//   11 left_hip 12 left_knee 13 left_foot   14 right_hip 15 right_knee 16 right_foot
// "Left" is the tracked person's left. Positions are metres in camera space: +Y up, +Z away from
// the sensor, +X to the sensor's left (Kinect v1 SDK skeleton space), so a person who faces the
// sensor faces -Z and has the left shoulder at the smaller x. An orientation, when a source gives
// one, is a 3x3 rotation whose COLUMNS are the joint's local axes in camera space. Confidence is
// 0..1 (0: not seen; sources that only know "inferred" use 0.5).
//
//   Result<JointMap> map = parse_joint_map(text, "rig.json");   // {"torso": "Hips", ...}
//   schema::SkeletonFrame f = ...;                              // from a source
//   f = synthesise_collars(f);                                  // Kinect, NiTE: no collars
//   schema::SkeletonFrame m = mirror_skeleton(f);               // --mirror
//   if (Status s = check_skeleton(f, "my source"); !s) ...       // names the joint and field
//
// Thread safety: plain values and pure functions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::avatar {

// Where a synthesised collar sits: this fraction of the way from the neck (the shoulder centre)
// to the shoulder on its side. The collar then lies on the neck-to-shoulder line, so a retargeted
// clavicle points along it, and near where the sternoclavicular joint of an adult sits (a
// modelling choice: no shared source measures collars; CMU's coincide with its neck point).
inline constexpr double kCollarFraction = 1.0 / 3.0;

// The joint that `j` becomes when left and right are swapped (left_elbow <-> right_elbow;
// torso, neck and head map to themselves).
schema::SkeletonJoint mirror_joint(schema::SkeletonJoint j);

// The joint called `name` ("torso", "left_elbow", ... as schema::joint_name spells it), or nullopt.
std::optional<schema::SkeletonJoint> joint_from_name(std::string_view name);

// Sets both collars from the neck and the shoulders: collar = neck + kCollarFraction * (shoulder
// - neck), confidence = min(neck, shoulder), no orientation. Everything else is kept. Used by
// every source that has no collar joint (Kinect v1, NiTE2, a BVH rig without clavicles).
schema::SkeletonFrame synthesise_collars(const schema::SkeletonFrame& frame);

// The mirror image of a frame, as if seen in a mirror held in the person's sagittal plane: left
// and right joints trade places and every position's x is negated (x -> -x, the reflection
// S = diag(-1, 1, 1) of camera space). An orientation R becomes S R S: the reflected axes with
// the local X axis negated back, so it stays a proper rotation (det +1, columns orthonormal) and
// describes the mirrored motion (a yaw to the left becomes a yaw to the right). Confidences move
// with their joints; user, sequence and time are kept. mirror_skeleton(mirror_skeleton(f)) == f
// exactly.
schema::SkeletonFrame mirror_skeleton(const schema::SkeletonFrame& frame);

// Whether every position and orientation is finite and every confidence is in [0, 1].
bool is_finite(const schema::SkeletonFrame& frame);

// The checks encode_skeleton_frame() makes, as a Status whose field names the joint:
// "joints[4] (left_shoulder).position" with what "not finite", "...confidence" "expected 0..1, found 1.5",
// "...orientation" "not a rotation ...". `source` becomes the error's source.
Status check_skeleton(const schema::SkeletonFrame& frame, const std::string& source);

// Which source joint feeds each of the 17 joints. Every source fills one in (its header and
// docs/avatar/body-sources.md list them), and the body program prints it.
struct JointMap {
  struct Entry {
    std::string name;  // the source's name for it ("HipCenter", "mixamorig:LeftArm")
    int index = -1;    // its index in the source (Kinect SDK index, BVH joint index); -1 unknown
    bool operator==(const Entry&) const = default;
  };
  // Indexed by schema::SkeletonJoint. nullopt: the source has no such joint and it is synthesised
  // (a collar) or left at the origin with confidence 0.
  std::array<std::optional<Entry>, schema::kSkeletonJointCount> joints{};

  const std::optional<Entry>& operator[](schema::SkeletonJoint j) const { return joints[static_cast<int>(j)]; }
  std::optional<Entry>& operator[](schema::SkeletonJoint j) { return joints[static_cast<int>(j)]; }
  bool operator==(const JointMap&) const = default;
};

// One line per joint: "torso <- HipCenter [0]", "left_collar <- (synthesised)".
std::string describe(const JointMap& map);

// A joint-map file: one JSON object whose keys are our joint names and whose values name the
// source joint, as a string (a BVH joint name, matched exactly) or a non-negative integer (an
// index, for sources that number their joints), or null (no such joint: synthesise it — allowed
// for the collars only). Keys may be left out only for the collars (synthesised). Example:
//   {"torso": "Hips", "neck": "Neck", "head": "Head", "left_shoulder": "LeftArm", ...}
// Fails (kParse) on text that is not JSON, (kInvalid) on anything else wrong; the error's source
// is `source` and its field the key: field "left_elbow", what "expected a joint name (a string)
// or an index, found true"; field "lefte_lbow", what "not a joint (expected one of torso, neck, ...)";
// field "right_knee", what "missing (only the collars may be left out)". At most 64 KiB.
inline constexpr std::size_t kMaxJointMapBytes = 64 * 1024;
Result<JointMap> parse_joint_map(std::string_view text, const std::string& source);
// Reads and parses a joint-map file; errors name the path.
Result<JointMap> read_joint_map(const std::filesystem::path& path);

}  // namespace avateer::avatar
