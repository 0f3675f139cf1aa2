// avateer/avatar_runtime/bvh_skeleton.h — a BVH clip (bvh.h) as 17-joint SkeletonFrames.
//
//   Result<BvhClip> clip = read_bvh_skeleton("131_01.bvh");       // names matched, units guessed
//   if (!clip) return clip.error();
//   std::cerr << clip->units.reason << "\n";                       // "guessed CMU unit: the head-to-foot ..."
//   for (const schema::SkeletonFrame& f : clip->frames) use(f);    // capture_time_ns = i * frame_time
//
// Joints. Each of the 17 joints is one BVH joint's origin (FK world position, bvh_kinematics.h),
// found by name (match_bvh_joints) or through a joint map (skeleton.h, a JSON file: --joint-map).
// Names are compared after normalise_joint_name(): lower case, the part up to the last ':' dropped
// ("mixamorig:LeftArm" -> "leftarm"), and ' ', '_', '-', '.' removed ("UpperArm_L" -> "upperarml").
// A side is a prefix "left"/"l" or a suffix "l"/"left" (right: "right"/"r"). Each joint takes the
// first candidate below that exists and no earlier joint took (joints in this order):
//   torso      hips, pelvis, hip (else the first ROOT)    the hips / pelvis: the root of the legs
//   neck       lowerneck, neck, neck1                     the neck's base (shoulder centre)
//   head       head
//   shoulders  upperarm, arm, humerus, shoulder           Mixamo LeftArm, Bandai UpperArm_L, CMU LeftShoulder
//   collars    collar, clavicle, shoulder                 CMU LeftCollar, Bandai Shoulder_L, Mixamo LeftShoulder
//   elbows     elbow, forearm, lowerarm, radius           CMU LeftElbow, Mixamo LeftForeArm, Bandai LowerArm_L
//   wrists     wrist, hand                                CMU LeftWrist, Mixamo LeftHand, Bandai Hand_L
//   hips       upleg, upperleg, thigh, femur, hip         Mixamo LeftUpLeg, Bandai UpperLeg_L, CMU LeftHip
//   knees      knee, lowerleg, shin, calf, tibia, leg     CMU LeftKnee, Bandai LowerLeg_L, Mixamo LeftLeg
//   feet       ankle, foot                                CMU LeftAnkle, Mixamo/Bandai LeftFoot/Foot_L (the ankle)
// So "Shoulder" is the shoulder where the rig has no upper-arm joint (CMU), and the collar where
// it has one (Mixamo, Bandai). CMU's neck is `lowerneck` (at the top of Chest2, where the collars
// start: the shoulder centre, like Kinect's ShoulderCenter), not `Neck` (1.6 units ≈ 9 cm higher,
// mid-neck); its head is `Head` (the skull base). A rig without collars gets them synthesised
// (skeleton.h). Every other joint is required: a missing one fails, naming it and the candidates.
// Note that CMU's LeftCollar/RightCollar sit exactly at lowerneck (offset 0): its collar bones run
// from the neck point itself, collinear with the synthesised ones' direction.
//
// Units. Positions come out in metres: BvhSkeletonOptions::metres_per_unit when set (--units),
// otherwise guessed from the skeleton's height (guess_bvh_units): the head-to-foot vertical extent
// (head joint's y minus the lower foot joint's y, in file units) of the rest pose or of frame 0,
// whichever is larger (Bandai's rest pose lies along X, so only frame 0 is upright), times each
// candidate unit — metre, centimetre, inch, CMU ASF unit (0.0254/0.45 m), millimetre — and the
// unit whose result is nearest (by ratio) to kReferenceExtentMetres wins. Measured extents
// (tests/avatar-runtime/bvh_skeleton_data_test.cpp): CMU 131 22.4-22.5 units (1.26-1.27 m in CMU
// units), scaled_131_01 1.26 m, Bandai Namco 120-130 cm; every shared clip is guessed right.
//
// Spaces. The BVH world is taken as camera space as it is (+Y up; no turn): a character facing
// +Z in its file faces away from the sensor, so a renderer that turns camera space to face the
// viewer shows its back. Measured on the shared clips (where the feet point, ankle to toe, at
// frame 0): CMU 131 faces +Z (01: (0.18, 0, 0.98); 03: (0.14, 0, 0.99)) and walks toward +Z;
// Bandai Namco faces about +Z too (the walks, waves and raises within 15 degrees of +Z; kick and
// punch 40-45 degrees toward -X, the dance 35 degrees toward +X, walk-turn-left starts facing +X).
// BvhSkeletonOptions::turn_degrees turns a clip about +Y (180: a +Z-facing character faces the
// sensor, as a tracked person does; `avateer-body --turn 180`).
//
// Orientations: each mapped joint's FK world rotation (columns = the joint's axes in the BVH
// world), confidence 1 for every mapped joint; synthesised collars carry none. These are the
// file's own joint frames: CMU's are world-aligned at its rest pose (a T-pose-like figure), but
// Bandai's have X along each bone (Maya joint orients), so a Bandai joint's frame is NOT
// identity when the figure stands upright. Set BvhSkeletonOptions::orientations = false to send
// positions only.
//
// Time: frame i has capture_time_ns = round(i * frame_time * 1e9); fps = 1 / frame_time.
//
// Failure: errors name the file (or `source`) and the joint: kInvalid "joint \"left_elbow\""
// "no BVH joint matches (tried elbow, forearm, lowerarm, radius with a left side)"; a joint map
// naming a joint the file lacks: field "left_elbow", what "no BVH joint \"LeftForeArm\"..."; a
// unit guess on a figure of no height: field "units". Thread safety: pure functions.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/avatar_runtime/bvh.h"
#include "avateer/avatar_runtime/skeleton.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::avatar {

// The head-to-foot extent a human figure's joints span, in metres (the head joint is the skull's
// base and the foot joint the ankle, so about 0.8 of the body height).
inline constexpr double kReferenceExtentMetres = 1.4;
// One inch in metres.
inline constexpr double kInch = 0.0254;

// "leftarm" from "mixamorig:LeftArm"; see the header comment.
std::string normalise_joint_name(std::string_view name);

// The 17 joints found among the BVH joints by name (rules above). Entries carry the BVH name and
// joint index; the collars are nullopt when the rig has none. Fails (kInvalid, field "joint
// \"<name>\"") when a required joint has no match.
Result<JointMap> match_bvh_joints(const BvhMotion& motion, const std::string& source);

// A joint map from a file (names matched exactly, or BVH joint indices) checked against the
// motion: every named joint exists, every index is in range. Returns the map with both the name
// and the index of every entry filled in.
Result<JointMap> resolve_joint_map(const JointMap& map, const BvhMotion& motion, const std::string& source);

// A unit factor and how it was chosen, for the program to print.
struct UnitChoice {
  double metres_per_unit = 1.0;
  std::string unit;         // "m", "cm", "inch", "CMU unit", "mm", or "given"
  double extent_units = 0;  // the head-to-foot extent measured, file units (0 when given)
  bool guessed = false;
  std::string reason;  // one line: what was measured and why this unit
};

// "m", "cm", "mm", "inch", "cmu" -> metres per unit. Fails (kInvalid, field "units").
Result<double> parse_units(std::string_view name);

// The guess described above, on a motion in file units (read with metres_per_unit 1; a motion
// the reader already converted is scaled by its own factor first, so the guess is the same).
// `map` says which joints are the head and the feet. Fails (kInvalid, field "units") when the
// extent is not positive (e.g. a figure lying flat in both the rest pose and frame 0).
Result<UnitChoice> guess_bvh_units(const BvhMotion& motion, const JointMap& map, const std::string& source);

struct BvhSkeletonOptions {
  std::optional<double> metres_per_unit;  // unset: guess (guess_bvh_units); else > 0 and finite
  std::optional<JointMap> joint_map;      // unset: match_bvh_joints
  bool orientations = true;               // FK world rotations of the mapped joints
  double turn_degrees = 0;                // turn the clip about +Y (positions and orientations)
};

struct BvhClip {
  std::string source;
  std::vector<schema::SkeletonFrame> frames;  // one per BVH frame; user empty, sequence = index
  double fps = 0;                             // 1 / frame_time
  JointMap joint_map;                         // as used, names and indices filled in
  UnitChoice units;
};

// The clip of a motion (in file units or converted, see guess_bvh_units). `source` names it.
Result<BvhClip> bvh_to_skeleton(const BvhMotion& motion, const std::string& source, const BvhSkeletonOptions& options = {});

// read_bvh (file units) then bvh_to_skeleton; errors name the path.
Result<BvhClip> read_bvh_skeleton(const std::filesystem::path& path, const BvhSkeletonOptions& options = {}, const BvhReadOptions& read_options = {});

}  // namespace avateer::avatar
