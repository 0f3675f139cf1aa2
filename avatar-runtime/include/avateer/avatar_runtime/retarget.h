// avateer/avatar_runtime/retarget.h — the paper's Algorithm 1 (Apostolakis & Daras, "Natural user
// interfaces for virtual character full body and facial animation in immersive virtual worlds"):
// a tracked 17-joint skeleton turned into the rotations of an avatar's bones.
//
//   Result<RetargetModel> m = prepare_retarget(retarget_rig(avatar));   // once per avatar
//   if (!m) return m.error();            // field "bind_positions[left_hip]": what is missing
//   Retargeter r(*m, {.filter = true});  // once per tracked user
//   for (each SkeletonFrame f) {
//     const RetargetedPose p = r.retarget(f, f.capture_time_ns * 1e-9);
//     ... pose_avatar(avatar, p) ...     // p.global: q_lo per joint; p.positions: re-chained
//   }
//
// The implementation is src/algorithm1_retarget.cpp, its steps named as in the paper; the torso
// frame is src/torso_frame.cpp; the options beyond the paper (twist, cones, the One Euro filter)
// are src/retarget_extras.cpp.
//
// ## The maths
// Offline (prepare_retarget), from the avatar's bind pose B (RetargetRig, avatar world space):
// every joint i the avatar has gets a bone to a child c: its designated child in the 17-joint tree
//   neck -> head, collar -> shoulder, shoulder -> elbow, elbow -> wrist, hip -> knee, knee -> foot
// or, where the avatar lacks that child (bind_positions nullopt, e.g. no elbow), the next joint
// down the same chain that the avatar has (shoulder -> wrist). Then
//   L_i = |B_c - B_i|                 the bone length (metres)
//   d_i = (B_c - B_i) / L_i           the rest direction (unit)
// A joint whose chain has no joint of the avatar below it (the head, the wrists, the feet, or an
// elbow of an avatar without hands) has a bone only when RetargetRig::bind_tips gives a point along
// it: then d_i points to the tip.
// Per frame (Retargeter::retarget), P the tracked positions in avatar space (see "Spaces"), for
// each joint i with a bone, in the tree's order (parents first):
//   s_i     = (P_c - P_i) / |P_c - P_i|   the tracked direction, to the same tracked joint c as the
//                                         avatar's bone (a tip bone: to the last tracked joint of
//                                         its chain, e.g. the wrist for an avatar arm without
//                                         elbow and hand nodes)
//   m_i     = d_i x s_i                   the rotation axis (unnormalised)
//   theta_i = acos(d_i . s_i)             the rotation angle
//   q_lo    = the rotation by theta_i about m_i / |m_i|: it takes d_i onto s_i, and is the bone's
//             global (avatar world) rotation relative to the bind pose. For d_i = -s_i (m_i = 0,
//             theta_i = 180 degrees) the axis is the last frame's axis of that bone, or before
//             one exists a fixed perpendicular of d_i (RetargetModel::stable_axis).
//   q_i     = (q_pa)^-1 q_lo              the bone's local rotation, q_pa the q_lo of its parent in
//                                         the 17-joint tree (schema::joint_parent)
//   X_c     = X_i + L_i q_lo d_i          positions re-chained from the root: |X_c - X_i| = L_i
//                                         always; with the options off q_lo d_i = s_i.
// The root (torso) has no bone: its rotation G_root comes from the torso frame F (torso_frame(), up
// to the neck, or to the head on an avatar without a neck):
//   G_root = F(P) F(B)^T
// or, once calibrated, from the torso's sensor orientation (see "The root"). Its position is
// X_torso = B_torso + root_translation. The joints that hang rigidly off the root — the neck, the
// hips, the collars (their tree parent is the neck, but they sit on the upper body, not on the
// head's bone), and a shoulder when the avatar has no collar — are re-chained as
//   X_j = X_torso + G_root (B_j - B_torso)
// Joints without a bone (tips, and joints the avatar lacks) get q_i = identity, so q_lo = q_pa: a
// hand without a tip follows its forearm. A joint the avatar lacks takes its nearest present
// ancestor's position. (So on an avatar without a neck the head has no bone and hangs off the
// root: it turns with the torso, or with the face's head pose in pose_avatar.)
// At the bind pose (P = B) every q_lo and q_i is the identity (to float rounding, about 1e-7).
//
// ## Spaces
// SkeletonFrame positions are camera space (DESIGN.md, skeleton.h: metres, +Y up, +Z away from the
// sensor, +X to the sensor's left, the person facing the sensor). Avatar space is glTF's (metres,
// +Y up, the avatar facing +Z, its left at +X). RetargetOptions::face_viewer (default) turns camera
// space by 180 degrees about +Y first, exactly: (x, y, z) -> (-x, y, -z), and an orientation R ->
// T R with T = diag(-1, 1, -1); so an avatar faces the viewer as the person faces the sensor, and
// the person's left (camera -X) becomes the avatar's left (+X). Without it, positions are used
// as they are. Mirroring (left and right swapped) is the source's business (skeleton.h).
//
// ## The root
// A sensor orientation of the torso (JointSample::orientation, columns the torso's axes) is not in
// the avatar's bind frame: its axes are the sensor's choice (OpenNI, a BVH rig's root). So it is
// calibrated against the torso frame once, at the first frame where both are good:
//   C = F(P_1)^T R_1                      (R_1 the sensor's torso orientation, in avatar space)
// and from then on, whenever the orientation is good,
//   G_root = R C^T F(B)^T
// which equals the torso-frame rotation at the calibration frame and follows the sensor after it
// (smoother than hips and shoulders, and it sees a twist of the torso they miss). A frame without
// a good orientation falls back to the torso frame; without either, the root holds.
// Root motion (RetargetOptions::root_motion): root_translation = k (P_torso - P_torso,1), the
// torso's displacement since the first frame with a good torso, times k = the avatar's leg length
// over the tracked leg length at that frame (hip -> knee -> foot, averaged over the sides seen;
// else the ratio of the torso -> neck lengths (the head: RetargetModel::torso_up); else 1).
//
// ## Failures
// Retargeter::retarget never fails and never returns a NaN. A joint is "good" when its position
// is finite and its confidence >= RetargetOptions::min_confidence (a NaN confidence is not). A bone
// whose joint or tracked child is not good, or whose tracked length is below kMinTrackedBone
// (P_c == P_i), holds: it keeps its last good LOCAL rotation q_i (identity before the first), so a
// held forearm keeps its elbow angle and follows its upper arm; RetargetedPose::held[i] says so.
// The root holds its last global rotation (and translation) when neither the torso frame nor the
// orientation is usable. Orientations that are absent, not finite or far from a rotation are
// ignored.
//
// ## Options beyond the paper (each off by default; all off is Algorithm 1 exactly)
// - twist: the rotation about the bone axis, which positions cannot see, from the joint's sensor
//   orientation R_i (the orientation of the bone that starts at joint i, as BVH and OpenNI give
//   it). At the first frame where bone i and R_i are both good: R_i,0 and q_lo,0 are kept. Later,
//   E = R_i R_i,0^-1 q_lo,0 q_lo^-1 is where the sensor says the bone has turned beyond q_lo; its
//   twist about s_i (swing-twist decomposition) is applied: q_lo <- twist(E, s_i) q_lo. The bone's
//   direction stays s_i. A frame without R_i keeps the last twist. Tips with a bind tip twist the
//   same way about their rest axis; tips without one do not twist.
// - cones: s_i is clamped to within cone_degrees of a reference: the retargeted direction of the
//   bone that ends at joint i (the upper arm for the forearm), or, for a bone hanging off the root,
//   its rest direction turned by G_root. It is turned towards the reference in their common plane.
// - filter: a One Euro filter (Casiez et al. 2012) on each measured rotation (the root's and each
//   good bone's q_lo, after twist and cones) as a 4-vector, sign-aligned to the previous filtered
//   value and renormalised; cutoff = filter_min_cutoff + filter_beta |dq/dt| (Hz), the derivative
//   itself low-passed at kFilterDerivativeCutoff. The step dt is `seconds` minus the previous
//   call's, clamped to [1e-6, 1] s. Positions are re-chained from the filtered rotations, so bone
//   lengths stay exact.
//
// Performance: Retargeter::retarget allocates nothing (tested). CPU time per skeleton, measured by
// bench/retarget_bench.cpp on this project's shared 2-core VM under load: about 0.4 microseconds
// with the options off (the bare paper loop with Eigen's FromTwoVectors: 0.2), 1.0 with the twist,
// 0.7 with the cones, 0.8 with the filter, 1.9 with all three.
// Thread safety: a Retargeter holds per-user state (the held rotations, the calibrations, the
// filters): one per user, used from one thread at a time. prepare_retarget and torso_frame are
// pure functions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>

#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/numerics/one_euro.h"

namespace avateer::avatar {

inline constexpr int kJointCount = schema::kSkeletonJointCount;  // 17
using Joint = schema::SkeletonJoint;

// A bind-pose bone shorter than this (metres) has no direction: its joint gets local identity and
// its child sits on it (X_c = X_i).
inline constexpr float kMinBindBone = 1e-6f;
// A tracked bone shorter than this (metres, |P_c - P_i|) has no direction this frame: it holds.
inline constexpr float kMinTrackedBone = 1e-5f;
// The One Euro filter's cutoff for the derivative (Hz), as in Casiez et al.
inline constexpr float kFilterDerivativeCutoff = 1.0f;

// The avatar side of the retargeting: its bind pose at the 17 joints, in avatar (world) space.
struct RetargetRig {
  // World position of each joint's node in the bind pose; nullopt where the avatar has no node for
  // that joint (then the bone above it runs on to the next joint the avatar has).
  std::array<std::optional<Eigen::Vector3f>, kJointCount> bind_positions{};
  // For a joint with no child node on the avatar (a wrist, a foot, the head, or an arm with no
  // elbow or hand below it): a point along its bone in the bind pose (for example the centroid of
  // the vertices it skins), so that it still has a rest direction. nullopt: no bone of its own.
  // Ignored where the joint has a child node.
  std::array<std::optional<Eigen::Vector3f>, kJointCount> bind_tips{};
};

// The offline step: bone lengths and rest directions. Value type, indexed by joint.
struct RetargetModel {
  std::array<float, kJointCount> bone_length{};               // L_i (metres); 0: no direction
  std::array<Eigen::Vector3f, kJointCount> rest_direction{};  // d_i (unit); zero when no direction
  // The avatar joint at the end of i's bone (its designated child, or the next present joint down
  // the chain), or -1 (a tip bone, or no bone). A zero-length bone still chains (X_c = X_i).
  std::array<int, kJointCount> bone_child{};
  // The tracked joint c of s_i = normalise(P_c - P_i): bone_child for a bone, the last joint of the
  // chain for a tip bone; -1 where the bone has no tracked direction (the joint has no direction).
  std::array<int, kJointCount> tracked_child{};
  // The joint whose bone ends at j (bone_child[a] == j), or -1: j hangs rigidly off the root
  // (neck, hips, collars, a shoulder without a collar) or is the root or absent.
  std::array<int, kJointCount> bone_parent{};
  // A fixed unit axis perpendicular to d_i, for d_i = -s_i before the bone has a last axis.
  std::array<Eigen::Vector3f, kJointCount> stable_axis{};
  // The joint the torso frame's up axis points to: the neck, or the head on an avatar without a
  // neck (then for the tracked frames too, so that the bind pose still gives the identity).
  Joint torso_up = Joint::kNeck;
  Eigen::Matrix3f bind_torso_frame = Eigen::Matrix3f::Identity();  // torso_frame() of the bind pose
  float leg_length = 0;                                            // the avatar's hip -> knee -> foot (mean of both sides), metres
  float spine_length = 0;                                          // the avatar's |B_up - B_torso| (up: torso_up), metres
  RetargetRig rig;

  bool has_joint(int j) const { return rig.bind_positions[j].has_value(); }
  bool has_direction(int j) const { return bone_length[j] > 0; }
};

// Fails (kInvalid, source "retarget rig", field "bind_positions[<joint name>]") when the rig lacks
// the torso, both the neck and the head, a hip or a shoulder (no torso frame), when the bind torso
// frame is degenerate, or when a position is not finite (also "bind_tips[<joint name>]").
Result<RetargetModel> prepare_retarget(const RetargetRig& rig);

// The torso frame of a set of positions (avatar space): columns
//   x = the person's left: (left hip - right hip) + (left shoulder - right shoulder), from the pairs
//       present (at least one), normalised;
//   y = up: positions[up] - torso (up: the neck, or the head for an avatar without a neck), made
//       orthogonal to x, normalised;
//   z = x cross y (forward).
// A rotation (orthonormal, det +1). nullopt when the torso, `up` or both pairs are missing, or the
// points are degenerate (coincident, or up parallel to left).
std::optional<Eigen::Matrix3f> torso_frame(const std::array<std::optional<Eigen::Vector3f>, kJointCount>& positions, Joint up = Joint::kNeck);

struct RetargetOptions {
  bool face_viewer = true;      // camera space turned 180 degrees about +Y (see "Spaces")
  float min_confidence = 0.3f;  // below it a joint is missing: hold its last good rotation
  // Root motion: the avatar's root moves by the tracked torso's displacement since the first good
  // frame, times bone-length ratio (avatar legs / tracked legs); off: the root stays at its bind
  // position.
  bool root_motion = true;
  // Beyond the paper, each off by default (Algorithm 1 exactly):
  bool twist = false;              // add the twist about s_i from the sensor's orientations
  bool cones = false;              // clamp each bone within a cone around its parent's direction
  float cone_degrees = 150.0f;     // the cone's half-angle, when `cones`
  bool filter = false;             // One Euro filter on each rotation
  float filter_min_cutoff = 1.0f;  // Hz
  float filter_beta = 0.5f;        // s/rad-ish: how fast the cutoff rises with the speed
};

// One frame's result, for all 17 joints, in avatar space.
struct RetargetedPose {
  // q_lo: the joint's global rotation relative to the bind pose (rotates d_i onto s_i). Joints
  // without a bone: their parent's (local identity).
  std::array<Eigen::Quaternionf, kJointCount> global{};
  std::array<Eigen::Quaternionf, kJointCount> local{};         // q_i = (q_pa)^-1 q_lo; the root: = global
  std::array<Eigen::Vector3f, kJointCount> positions{};        // re-chained from the root (metres)
  Eigen::Vector3f root_translation = Eigen::Vector3f::Zero();  // added to the bind root position
  std::array<bool, kJointCount> held{};                        // this frame's rotation is the last good one

  RetargetedPose() {
    global.fill(Eigen::Quaternionf::Identity());
    local.fill(Eigen::Quaternionf::Identity());
    positions.fill(Eigen::Vector3f::Zero());
  }
};

class Retargeter {
 public:
  explicit Retargeter(RetargetModel model, RetargetOptions options = {});
  // Algorithm 1 for one frame; `seconds` (monotonic) drives the filters. Never returns NaN: a NaN,
  // missing or low-confidence input holds the last good rotation (identity before the first).
  // Allocates nothing.
  RetargetedPose retarget(const schema::SkeletonFrame& frame, double seconds);
  const RetargetModel& model() const { return model_; }
  const RetargetOptions& options() const { return options_; }
  void reset();  // forget the held rotations, the calibrations, the filters and the first frame

  // Per-joint state of the One Euro filter (public only so that retarget_extras.cpp can take it).
  struct OneEuro {
    Eigen::Vector4f value = Eigen::Vector4f::Zero();       // last filtered quaternion coeffs
    Eigen::Vector4f derivative = Eigen::Vector4f::Zero();  // its low-passed rate (1/s)
    bool started = false;
  };
  // Per-joint state of the twist option.
  struct Twist {
    // R_i,0^-1 q_lo,0 (avatar space; q_pa,0 for a tip): the sensor and the bone at the first frame.
    Eigen::Matrix3f sensor0_inverse_base0 = Eigen::Matrix3f::Identity();
    Eigen::Quaternionf rest_twist = Eigen::Quaternionf::Identity();  // the last twist, about d_i
    bool started = false;
  };

 private:
  // The steps of retarget() around the paper's per-bone loop (algorithm1_retarget.cpp).
  struct Tracked;  // the frame's good joints in avatar space, and their sensor orientations
  numerics::OneEuroTimeStep<float> filter_step(double seconds);
  Tracked tracked_joints(const schema::SkeletonFrame& frame) const;
  void retarget_root(const Tracked& t, const numerics::OneEuroTimeStep<float>& step, RetargetedPose& out);
  bool aims_a_bone(int i) const;
  void follow_parent(int i, const Tracked& t, RetargetedPose& out);
  std::optional<Eigen::Vector3f> tracked_direction(const Tracked& t, int i) const;
  void hold_last_rotation(int i, RetargetedPose& out, Eigen::Vector3f& u_i);
  Eigen::Vector3f within_cone(int i, const Eigen::Vector3f& s_i, const RetargetedPose& out, const std::array<Eigen::Vector3f, kJointCount>& u) const;
  Eigen::Quaternionf twisted(const Eigen::Quaternionf& base, int i, const Tracked& t);
  void rechain_positions(const std::array<Eigen::Vector3f, kJointCount>& u, RetargetedPose& out) const;

  RetargetModel model_;
  RetargetOptions options_;
  std::array<int, kJointCount> parent_{};  // schema::joint_parent, -1 the root
  float cos_cone_ = 1, sin_cone_ = 0;      // of options_.cone_degrees
  // Per-user state: plain values, no heap.
  std::array<Eigen::Quaternionf, kJointCount> last_local_{};  // last good q_i (the root: global)
  std::array<Eigen::Vector3f, kJointCount> last_axis_{};      // last m_i (|m_i| > 1e-3), zero before one
  std::array<Twist, kJointCount> twist_{};
  std::array<OneEuro, kJointCount> filter_{};
  std::optional<Eigen::Vector3f> first_torso_;  // P_torso,1
  float root_scale_ = 1;                        // k
  Eigen::Vector3f last_root_translation_ = Eigen::Vector3f::Zero();
  std::optional<Eigen::Matrix3f> root_sensor_offset_;  // C
  double last_seconds_ = 0;
  bool has_last_seconds_ = false;
};

}  // namespace avateer::avatar
