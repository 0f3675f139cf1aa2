// Algorithm 1 (retarget.h) on synthetic rigs: the offline step, the bind pose, bone lengths and
// directions, the root, degenerate and missing input. The options beyond the paper are in
// retarget_options_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "avateer/avatar_runtime/retarget.h"
#include "retarget_fixtures.h"

namespace avateer::avatar {
namespace {

using namespace retarget_fixtures;
using Eigen::Quaternionf;
using Eigen::Vector3f;

RetargetModel model_of(const RetargetRig& rig) {
  Result<RetargetModel> m = prepare_retarget(rig);
  EXPECT_TRUE(m.ok()) << m.error().message();
  return m.ok() ? m.value() : RetargetModel{};
}

bool is_identity(const Quaternionf& q, float tolerance) { return std::abs(std::abs(q.w()) - 1.0f) <= tolerance && q.vec().norm() <= tolerance; }

// Every bone's re-chained length and retargeted direction against the tracked frame.
void expect_lengths_and_directions(const RetargetModel& m, const Positions& tracked, const RetargetedPose& pose, float max_degrees) {
  ASSERT_TRUE(all_finite(pose));
  for (int i = 0; i < kJointCount; ++i) {
    const int c = m.bone_child[i];
    if (c >= 0) {
      EXPECT_NEAR((pose.positions[c] - pose.positions[i]).norm(), m.bone_length[i], 1e-5f * std::max(1.0f, m.bone_length[i]))
          << "bone " << schema::joint_name(static_cast<Joint>(i));
    }
    const int t = m.tracked_child[i];
    if (t >= 0 && m.has_direction(i) && !pose.held[i]) {
      const Vector3f s = tracked[t] - tracked[i];
      EXPECT_LT(angle_degrees(pose.global[i] * m.rest_direction[i], s), max_degrees) << "bone " << schema::joint_name(static_cast<Joint>(i));
    }
  }
}

TEST(PrepareRetarget, BoneLengthsDirectionsAndChains) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  const int le = at(Joint::kLeftElbow), lw = at(Joint::kLeftWrist);
  EXPECT_EQ(m.bone_child[le], lw);
  EXPECT_EQ(m.tracked_child[le], lw);
  EXPECT_EQ(m.bone_parent[lw], le);
  EXPECT_NEAR(m.bone_length[le], (b[lw] - b[le]).norm(), 1e-6f);
  EXPECT_LT((m.rest_direction[le] - (b[lw] - b[le]).normalized()).norm(), 1e-6f);
  EXPECT_NEAR(m.stable_axis[le].dot(m.rest_direction[le]), 0.0f, 1e-6f);
  EXPECT_NEAR(m.stable_axis[le].norm(), 1.0f, 1e-6f);
  // The root and the tips have no bone; the root's rigid children have no bone parent.
  for (Joint j : {Joint::kTorso, Joint::kHead, Joint::kLeftWrist, Joint::kRightWrist, Joint::kLeftFoot, Joint::kRightFoot}) {
    EXPECT_EQ(m.bone_child[at(j)], -1) << schema::joint_name(j);
    EXPECT_FALSE(m.has_direction(at(j))) << schema::joint_name(j);
  }
  for (Joint j : {Joint::kNeck, Joint::kLeftCollar, Joint::kRightCollar, Joint::kLeftHip, Joint::kRightHip}) {
    EXPECT_EQ(m.bone_parent[at(j)], -1) << schema::joint_name(j);
  }
  EXPECT_EQ(m.bone_child[at(Joint::kNeck)], at(Joint::kHead));
  EXPECT_EQ(m.bone_child[at(Joint::kLeftCollar)], at(Joint::kLeftShoulder));
  // The bind torso frame: left = +X, up = +Y, forward = +Z (nearly: the rig leans a little).
  EXPECT_GT(m.bind_torso_frame(0, 0), 0.99f);
  EXPECT_GT(m.bind_torso_frame(1, 1), 0.99f);
  EXPECT_GT(m.bind_torso_frame(2, 2), 0.99f);
  const float legs = ((b[at(Joint::kLeftKnee)] - b[at(Joint::kLeftHip)]).norm() + (b[at(Joint::kLeftFoot)] - b[at(Joint::kLeftKnee)]).norm());
  EXPECT_NEAR(m.leg_length, legs, 1e-5f);
}

TEST(PrepareRetarget, MissingJointsChainToTheNextOne) {
  Positions b = tpose_positions();
  RetargetRig rig = rig_from(b);
  rig.bind_positions[at(Joint::kLeftElbow)].reset();    // an arm without an elbow
  rig.bind_positions[at(Joint::kRightCollar)].reset();  // a shoulder without a collar
  rig.bind_positions[at(Joint::kRightWrist)].reset();   // a forearm without a hand, with a tip
  rig.bind_tips[at(Joint::kRightElbow)] = Vector3f(-0.6f, 1.42f, 0.0f);
  rig.bind_tips[at(Joint::kHead)] = Vector3f(0.0f, 1.8f, 0.03f);  // a real tip: a twist axis only
  const RetargetModel m = model_of(rig);
  const int ls = at(Joint::kLeftShoulder), lw = at(Joint::kLeftWrist);
  EXPECT_EQ(m.bone_child[ls], lw);
  EXPECT_EQ(m.tracked_child[ls], lw);
  EXPECT_NEAR(m.bone_length[ls], (b[lw] - b[ls]).norm(), 1e-6f);
  EXPECT_FALSE(m.has_direction(at(Joint::kLeftElbow)));
  EXPECT_EQ(m.bone_parent[at(Joint::kRightShoulder)], -1);
  const int re = at(Joint::kRightElbow);
  EXPECT_EQ(m.bone_child[re], -1);
  EXPECT_EQ(m.tracked_child[re], at(Joint::kRightWrist));
  EXPECT_TRUE(m.has_direction(re));
  EXPECT_EQ(m.tracked_child[at(Joint::kHead)], -1);
  EXPECT_TRUE(m.has_direction(at(Joint::kHead)));
}

TEST(PrepareRetarget, FailsNamingTheField) {
  RetargetRig rig = tpose_rig();
  rig.bind_positions[at(Joint::kLeftHip)].reset();
  Result<RetargetModel> m = prepare_retarget(rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(m.error().field(), "bind_positions[left_hip]");

  rig = tpose_rig();
  rig.bind_positions[at(Joint::kLeftElbow)] = Vector3f(0, std::numeric_limits<float>::quiet_NaN(), 0);
  m = prepare_retarget(rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().field(), "bind_positions[left_elbow]");
  EXPECT_NE(m.error().message().find("not finite"), std::string::npos) << m.error().message();

  rig = tpose_rig();
  rig.bind_tips[at(Joint::kHead)] = Vector3f(std::numeric_limits<float>::infinity(), 0, 0);
  m = prepare_retarget(rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().field(), "bind_tips[head]");

  rig = tpose_rig();  // every joint at one point: no torso frame
  for (auto& p : rig.bind_positions) p = Vector3f(0, 1, 0);
  m = prepare_retarget(rig);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().field(), "bind_positions");
}

TEST(TorsoFrame, AxesFromHipsShouldersAndNeck) {
  std::array<std::optional<Vector3f>, kJointCount> p;
  const Positions b = tpose_positions();
  for (int j = 0; j < kJointCount; ++j) p[j] = b[j];
  // A rigid turn of the points turns the frame by the same rotation.
  const Eigen::Matrix3f r = Eigen::AngleAxisf(0.7f, Vector3f(0.2f, 1.0f, -0.3f).normalized()).toRotationMatrix();
  std::array<std::optional<Vector3f>, kJointCount> q;
  for (int j = 0; j < kJointCount; ++j) q[j] = r * b[j] + Vector3f(1, 2, 3);
  const auto f = torso_frame(p), g = torso_frame(q);
  ASSERT_TRUE(f && g);
  EXPECT_LT((*g - r * *f).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT((f->transpose() * *f - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_NEAR(f->determinant(), 1.0f, 1e-6f);
  // One pair is enough; none, or a missing neck, is not; coincident points are degenerate.
  q = p;
  q[at(Joint::kLeftHip)].reset();
  EXPECT_TRUE(torso_frame(q).has_value());
  q[at(Joint::kLeftShoulder)].reset();
  EXPECT_FALSE(torso_frame(q).has_value());
  q = p;
  q[at(Joint::kNeck)].reset();
  EXPECT_FALSE(torso_frame(q).has_value());
  const auto to_head = torso_frame(q, Joint::kHead);  // up to the head instead
  ASSERT_TRUE(to_head.has_value());
  EXPECT_GT(to_head->col(1).dot(Vector3f::UnitY()), 0.99f);
  q = p;
  q[at(Joint::kNeck)] = *q[at(Joint::kTorso)] + Vector3f(1, 0, 0);  // up parallel to left
  EXPECT_FALSE(torso_frame(q).has_value());
  for (auto& x : q) x = Vector3f(0, 0, 0);
  EXPECT_FALSE(torso_frame(q).has_value());
}

// The acceptance test: positions equal to the rig's bind positions, pre-rotated into camera space
// by the inverse of face_viewer, give q_lo = q_i = identity to 1e-6.
TEST(Retarget, BindPoseGivesIdentityRotations) {
  std::mt19937 rng(7);
  const Eigen::Matrix3f to_camera = Eigen::AngleAxisf(std::numbers::pi_v<float>, Vector3f::UnitY()).inverse().toRotationMatrix();
  for (int trial = 0; trial < 20; ++trial) {
    // The T-pose, then bind poses that are not T-poses (bent, turned: any rig).
    const Positions b = trial == 0 ? tpose_positions() : random_pose(tpose_positions(), rng, 60.0f);
    const RetargetRig rig = rig_from(b);
    Result<RetargetModel> m = prepare_retarget(rig);
    ASSERT_TRUE(m.ok()) << m.error().message();
    Retargeter r(*m);
    schema::SkeletonFrame f;
    for (int j = 0; j < kJointCount; ++j) {
      f.joints[j].position = to_camera * b[j];
      f.joints[j].confidence = 1;
    }
    const RetargetedPose pose = r.retarget(f, 0.0);
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_TRUE(is_identity(pose.global[j], 1e-6f))
          << "trial " << trial << " " << schema::joint_name(static_cast<Joint>(j)) << " q_lo " << pose.global[j].coeffs().transpose();
      EXPECT_TRUE(is_identity(pose.local[j], 1e-6f)) << "trial " << trial << " " << schema::joint_name(static_cast<Joint>(j));
      EXPECT_LT((pose.positions[j] - b[j]).norm(), 1e-5f) << "trial " << trial << " " << schema::joint_name(static_cast<Joint>(j));
      EXPECT_FALSE(pose.held[j]);
    }
    EXPECT_LT(pose.root_translation.norm(), 1e-6f);
  }
}

// Bone lengths stay the avatar's and directions follow the tracked ones, for skeletons of any
// shape and size (random directions and lengths), frame after frame.
TEST(Retarget, LengthsConstantAndDirectionsMatchTracked) {
  const RetargetModel m = model_of(tpose_rig());
  Retargeter r(m);
  std::mt19937 rng(42);
  for (int frame = 0; frame < 2000; ++frame) {
    const Positions tracked = random_skeleton(rng);
    const RetargetedPose pose = r.retarget(frame_from_avatar(tracked), frame / 30.0);
    for (int j = 0; j < kJointCount; ++j) ASSERT_FALSE(pose.held[j]) << frame;
    expect_lengths_and_directions(m, tracked, pose, 0.01f);
    // local and global agree: q_lo = q_pa q_i.
    for (int j = 1; j < kJointCount; ++j) {
      EXPECT_LT(angle_degrees(pose.global[j], pose.global[parent(j)] * pose.local[j]), 0.01f);
    }
    if (HasFailure()) break;
  }
}

TEST(Retarget, AvatarWithoutElbowsCollarsOrHands) {
  Positions b = tpose_positions();
  RetargetRig rig = rig_from(b);
  rig.bind_positions[at(Joint::kLeftElbow)].reset();
  rig.bind_positions[at(Joint::kRightElbow)].reset();
  rig.bind_positions[at(Joint::kLeftCollar)].reset();
  rig.bind_positions[at(Joint::kRightWrist)].reset();
  rig.bind_positions[at(Joint::kLeftKnee)].reset();
  rig.bind_tips[at(Joint::kRightShoulder)] = Vector3f(-0.5f, 1.40f, 0.0f);
  const RetargetModel m = model_of(rig);
  Retargeter r(m);
  std::mt19937 rng(3);
  for (int frame = 0; frame < 500; ++frame) {
    const Positions tracked = random_skeleton(rng);
    const RetargetedPose pose = r.retarget(frame_from_avatar(tracked), frame / 30.0);
    expect_lengths_and_directions(m, tracked, pose, 0.01f);
    // The shoulder's bone points at the tracked wrist; an absent joint sits on its parent.
    const int ls = at(Joint::kLeftShoulder), lw = at(Joint::kLeftWrist);
    EXPECT_LT(angle_degrees(pose.positions[lw] - pose.positions[ls], tracked[lw] - tracked[ls]), 0.01f);
    EXPECT_EQ(pose.positions[at(Joint::kLeftElbow)], pose.positions[ls]);
    EXPECT_EQ(pose.positions[at(Joint::kLeftCollar)], pose.positions[at(Joint::kNeck)]);
    // The right shoulder's tip bone points at the last tracked joint of its chain, the wrist.
    const int rs = at(Joint::kRightShoulder), rw = at(Joint::kRightWrist);
    EXPECT_LT(angle_degrees(pose.global[rs] * m.rest_direction[rs], tracked[rw] - tracked[rs]), 0.01f);
    if (HasFailure()) break;
  }
}

// An avatar like Kenney's mini characters: torso, head, whole arms and legs (shoulders and hips
// with bind tips), no neck, collars, elbows, wrists, knees or feet. The torso frame's up axis
// goes to the head; the arms point at the tracked wrists, the legs at the tracked feet.
TEST(Retarget, AvatarWithoutNeckAndWithWholeLimbs) {
  const Positions b = tpose_positions();
  RetargetRig rig;
  for (Joint j : {Joint::kTorso, Joint::kHead, Joint::kLeftShoulder, Joint::kRightShoulder, Joint::kLeftHip, Joint::kRightHip}) {
    rig.bind_positions[at(j)] = b[at(j)];
  }
  for (auto [j, end] : {std::pair{Joint::kLeftShoulder, Joint::kLeftWrist}, std::pair{Joint::kRightShoulder, Joint::kRightWrist},
                        std::pair{Joint::kLeftHip, Joint::kLeftFoot}, std::pair{Joint::kRightHip, Joint::kRightFoot}}) {
    rig.bind_tips[at(j)] = 0.5f * (b[at(j)] + b[at(end)]);  // the limb's middle, as a vertex centroid would be
  }
  const RetargetModel m = model_of(rig);
  EXPECT_EQ(m.torso_up, Joint::kHead);
  EXPECT_EQ(m.tracked_child[at(Joint::kLeftShoulder)], at(Joint::kLeftWrist));
  EXPECT_EQ(m.tracked_child[at(Joint::kRightHip)], at(Joint::kRightFoot));
  Retargeter r(m);
  schema::SkeletonFrame bind = frame_from_avatar(b);
  const RetargetedPose at_bind = r.retarget(bind, 0.0);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_TRUE(is_identity(at_bind.global[j], 1e-6f)) << schema::joint_name(static_cast<Joint>(j));
  }
  std::mt19937 rng(8);
  for (int frame = 0; frame < 300; ++frame) {
    const Positions tracked = random_pose(b, rng, 80.0f);
    const RetargetedPose pose = r.retarget(frame_from_avatar(tracked), frame / 30.0);
    expect_lengths_and_directions(m, tracked, pose, 0.01f);
    for (int j = 0; j < kJointCount; ++j) EXPECT_FALSE(pose.held[j]) << schema::joint_name(static_cast<Joint>(j));
    // The head hangs off the root: it keeps its offset from the torso, turned by the root.
    EXPECT_LT((pose.positions[at(Joint::kHead)] - pose.positions[0] - pose.global[0] * (b[at(Joint::kHead)] - b[0])).norm(), 1e-5f);
    if (HasFailure()) break;
  }
  // Neither a neck nor a head: no torso frame.
  rig.bind_positions[at(Joint::kHead)].reset();
  Result<RetargetModel> none = prepare_retarget(rig);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().field(), "bind_positions[neck]");
}

// The whole bind pose turned and moved rigidly: the root's rotation is that turn (from the torso
// frame), every bone points where the turn puts it, every joint lands where the turn puts it; the
// root moves by the displacement since the first frame.
TEST(Retarget, RootFromTorsoFrameAndRootMotion) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  Retargeter r(m);
  ASSERT_TRUE(all_finite(r.retarget(frame_from_avatar(b), 0.0)));  // the first frame: no motion yet
  const Quaternionf turn(Eigen::AngleAxisf(1.2f, Vector3f(0.1f, 1.0f, 0.2f).normalized()));
  const Vector3f move(0.3f, 0.05f, -1.0f);
  Positions moved;
  for (int j = 0; j < kJointCount; ++j) moved[j] = turn * (b[j] - b[0]) + b[0] + move;
  const RetargetedPose pose = r.retarget(frame_from_avatar(moved), 1.0 / 30);
  EXPECT_LT(angle_degrees(pose.global[0], turn), 1e-3f);
  for (int j = 0; j < kJointCount; ++j) {
    // A bone's q_lo is the shortest turn of d_i onto s_i = turn d_i: the same direction as the
    // turn (not the same rotation: the turn's twist about the bone is invisible to positions).
    if (m.has_direction(j)) {
      EXPECT_LT(angle_degrees(pose.global[j] * m.rest_direction[j], turn * m.rest_direction[j]), 1e-3f) << schema::joint_name(static_cast<Joint>(j));
    }
    EXPECT_LT((pose.positions[j] - moved[j]).norm(), 1e-5f) << schema::joint_name(static_cast<Joint>(j));
  }
  EXPECT_LT((pose.root_translation - move).norm(), 1e-5f);

  // A tracked person half the avatar's size: the root moves twice as far (leg-length ratio).
  Retargeter small(m);
  Positions half;
  for (int j = 0; j < kJointCount; ++j) half[j] = 0.5f * b[j];
  (void)small.retarget(frame_from_avatar(half), 0.0);
  for (int j = 0; j < kJointCount; ++j) half[j] += move;
  EXPECT_LT((small.retarget(frame_from_avatar(half), 0.1).root_translation - 2.0f * move).norm(), 1e-5f);

  // Root motion off: the root stays at its bind position.
  Retargeter still(m, {.root_motion = false});
  (void)still.retarget(frame_from_avatar(b), 0.0);
  const RetargetedPose p2 = still.retarget(frame_from_avatar(moved), 0.1);
  EXPECT_EQ(p2.root_translation, Vector3f::Zero());
  EXPECT_EQ(p2.positions[0], b[0]);
}

// The person's left stays the avatar's left: with face_viewer, a person raising the left arm
// (camera -X side) raises the avatar's left arm (+X); without it, positions are taken as they are.
TEST(Retarget, FaceViewerKeepsLeftLeft) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  Positions raised = b;
  const int ls = at(Joint::kLeftShoulder), le = at(Joint::kLeftElbow), lw = at(Joint::kLeftWrist);
  raised[le] = raised[ls] + Vector3f(0, (b[le] - b[ls]).norm(), 0);
  raised[lw] = raised[le] + Vector3f(0, (b[lw] - b[le]).norm(), 0);
  schema::SkeletonFrame f = frame_from_avatar(raised);
  EXPECT_LT(f.joints[ls].position.x(), 0.0f);  // camera space: the person's left at smaller x
  Retargeter r(m);
  const RetargetedPose pose = r.retarget(f, 0.0);
  EXPECT_LT(angle_degrees(pose.global[ls] * m.rest_direction[ls], Vector3f::UnitY()), 0.01f);
  EXPECT_GT(pose.positions[lw].y(), b[lw].y() + 0.3f);
  EXPECT_LT(angle_degrees(pose.global[at(Joint::kRightShoulder)], Quaternionf::Identity()), 0.01f);

  Retargeter as_is(m, {.face_viewer = false});
  for (auto& j : f.joints) j.position = flip(j.position);
  const RetargetedPose same = as_is.retarget(f, 0.0);
  for (int j = 0; j < kJointCount; ++j) EXPECT_LT(angle_degrees(same.global[j], pose.global[j]), 1e-3f);
}

// d = s gives the identity (the bind pose test); d = -s a half-turn about an axis perpendicular
// to d: the bone's last axis when it has one (continuity as it comes to -d), else the fixed one.
TEST(Retarget, AntiParallelBonesTurnAboutAStableAxis) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  const int le = at(Joint::kLeftElbow), lw = at(Joint::kLeftWrist);
  const float forearm = (b[lw] - b[le]).norm();
  const Vector3f d = m.rest_direction[le];
  auto folded = [&](float degrees, const Vector3f& axis) {
    Positions p = b;
    p[lw] = p[le] + forearm * (Eigen::AngleAxisf(degrees * std::numbers::pi_v<float> / 180.0f, axis) * d);
    return p;
  };
  // No history: the fixed axis.
  {
    Retargeter r(m);
    Positions p = b;
    p[lw] = p[le] - forearm * d;  // exactly back along the rest direction
    const RetargetedPose pose = r.retarget(frame_from_avatar(p), 0.0);
    ASSERT_TRUE(all_finite(pose));
    EXPECT_FALSE(pose.held[le]);
    EXPECT_LT(angle_degrees(pose.global[le] * d, -d), 0.01f);
    EXPECT_NEAR(std::abs(pose.global[le].w()), 0.0f, 1e-3f);
    EXPECT_NEAR(std::abs(pose.global[le].vec().normalized().dot(m.stable_axis[le])), 1.0f, 1e-3f);
  }
  // Coming to -d by turning about two different axes: each ends on its own axis, without a jump.
  for (const Vector3f& axis : {Vector3f(0, 0, 1), Vector3f(0, 1, 0.3f).normalized()}) {
    const Vector3f perp_axis = (axis - axis.dot(d) * d).normalized();
    Retargeter r(m);
    RetargetedPose before;
    for (float deg = 150.0f; deg < 179.995f; deg += 0.5f) before = r.retarget(frame_from_avatar(folded(deg, perp_axis)), 0.0);
    const RetargetedPose at_180 = r.retarget(frame_from_avatar(folded(180.0f, perp_axis)), 0.0);
    ASSERT_TRUE(all_finite(at_180));
    EXPECT_LT(angle_degrees(at_180.global[le] * d, folded(180.0f, perp_axis)[lw] - b[le]), 0.01f);
    EXPECT_LT(angle_degrees(at_180.global[le], before.global[le]), 0.6f);  // the last step was 0.5 degrees
    EXPECT_GT(std::abs(at_180.global[le].vec().normalized().dot(perp_axis)), 0.999f);
  }
}

TEST(Retarget, ZeroLengthTrackedBoneHolds) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  Retargeter r(m);
  std::mt19937 rng(5);
  const Positions good = random_pose(b, rng, 70.0f);
  const RetargetedPose first = r.retarget(frame_from_avatar(good), 0.0);
  Positions p = random_pose(b, rng, 70.0f);
  const int le = at(Joint::kLeftElbow), lw = at(Joint::kLeftWrist);
  p[lw] = p[le];  // P_c == P_i
  const RetargetedPose pose = r.retarget(frame_from_avatar(p), 1.0 / 30);
  ASSERT_TRUE(all_finite(pose));
  EXPECT_TRUE(pose.held[le]);
  for (int j = 0; j < kJointCount; ++j) {
    if (j != le) {
      EXPECT_FALSE(pose.held[j]) << schema::joint_name(static_cast<Joint>(j));
    }
  }
  // The held forearm keeps its elbow angle (local rotation) and follows the upper arm.
  EXPECT_LT(angle_degrees(pose.local[le], first.local[le]), 1e-4f);
  EXPECT_LT(angle_degrees(pose.global[le], pose.global[at(Joint::kLeftShoulder)] * first.local[le]), 1e-3f);
  expect_lengths_and_directions(m, p, pose, 0.01f);
}

TEST(Retarget, BadInputHoldsAndNeverGivesNaN) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const int ls = at(Joint::kLeftShoulder), le = at(Joint::kLeftElbow);
  std::mt19937 rng(11);
  const Positions pose_a = random_pose(b, rng, 60.0f);

  // Before any good frame: identity; afterwards: the last good local rotation.
  for (int kind = 0; kind < 4; ++kind) {
    Retargeter r(m);
    auto spoil = [&](schema::SkeletonFrame f) {
      schema::JointSample& e = f.joints[le];
      if (kind == 0) e.position.x() = nan;
      if (kind == 1) e.position.y() = -inf;
      if (kind == 2) e.confidence = 0.1f;  // below min_confidence (0.3)
      if (kind == 3) e.confidence = nan;
      return f;
    };
    const RetargetedPose early = r.retarget(spoil(frame_from_avatar(pose_a)), 0.0);
    ASSERT_TRUE(all_finite(early)) << kind;
    EXPECT_TRUE(early.held[ls] && early.held[le]) << kind;  // the upper arm ends at the elbow
    EXPECT_TRUE(is_identity(early.local[ls], 1e-6f) && is_identity(early.local[le], 1e-6f)) << kind;
    EXPECT_FALSE(early.held[at(Joint::kRightElbow)]) << kind;

    const RetargetedPose good = r.retarget(frame_from_avatar(pose_a), 0.1);
    const RetargetedPose later = r.retarget(spoil(frame_from_avatar(random_pose(b, rng, 60.0f))), 0.2);
    ASSERT_TRUE(all_finite(later)) << kind;
    EXPECT_TRUE(later.held[ls] && later.held[le]) << kind;
    EXPECT_LT(angle_degrees(later.local[ls], good.local[ls]), 1e-4f) << kind;
    EXPECT_LT(angle_degrees(later.local[le], good.local[le]), 1e-4f) << kind;
    for (int i = 0; i < kJointCount; ++i) {
      const int c = m.bone_child[i];
      if (c >= 0) {
        EXPECT_NEAR((later.positions[c] - later.positions[i]).norm(), m.bone_length[i], 1e-5f) << kind;
      }
    }
  }

  // A frame of nothing but NaN, then of zeros: everything holds, nothing is NaN.
  Retargeter r(m);
  const RetargetedPose good = r.retarget(frame_from_avatar(pose_a), 0.0);
  schema::SkeletonFrame all_nan = frame_from_avatar(pose_a);
  for (auto& j : all_nan.joints) {
    j.position.setConstant(nan);
    j.orientation = Eigen::Matrix3f::Constant(nan);
  }
  const RetargetedPose held = r.retarget(all_nan, 0.1);
  ASSERT_TRUE(all_finite(held));
  EXPECT_TRUE(held.held[0]);
  EXPECT_LT(angle_degrees(held.global[0], good.global[0]), 1e-4f);
  EXPECT_LT((held.root_translation - good.root_translation).norm(), 1e-6f);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_LT(angle_degrees(held.global[j], good.global[j]), 1e-3f) << schema::joint_name(static_cast<Joint>(j));
    EXPECT_LT((held.positions[j] - good.positions[j]).norm(), 1e-5f) << schema::joint_name(static_cast<Joint>(j));
  }
  schema::SkeletonFrame zeros;  // every joint at the origin, confidence 0
  ASSERT_TRUE(all_finite(r.retarget(zeros, 0.2)));
  for (auto& j : zeros.joints) j.confidence = 1;  // every joint at the origin, confident
  const RetargetedPose degenerate = r.retarget(zeros, 0.3);
  ASSERT_TRUE(all_finite(degenerate));
  for (int j = 0; j < kJointCount; ++j) {
    if (m.has_direction(j)) {
      EXPECT_TRUE(degenerate.held[j]) << schema::joint_name(static_cast<Joint>(j));
    }
  }
  EXPECT_TRUE(degenerate.held[0]);  // no torso frame
  // Timestamps going backwards or NaN do not break the filter.
  Retargeter f(m, {.filter = true});
  for (double t : {0.0, 0.1, 0.05, static_cast<double>(nan), 0.05, 1e9}) {
    ASSERT_TRUE(all_finite(f.retarget(frame_from_avatar(random_pose(b, rng, 40.0f)), t))) << t;
  }
}

// The root from the torso's sensor orientation: calibrated against the torso frame at the first
// frame with both, then following the sensor whenever it is good.
TEST(Retarget, RootFromSensorOrientation) {
  const Positions b = tpose_positions();
  const RetargetModel m = model_of(rig_from(b));
  Retargeter r(m);
  auto turned = [&](const Quaternionf& q) {
    Positions p;
    for (int j = 0; j < kJointCount; ++j) p[j] = q * (b[j] - b[0]) + b[0];
    return p;
  };
  // The sensor's torso axes are its own business: any fixed rotation from the body's frame.
  const Quaternionf sensor_rest(Eigen::AngleAxisf(2.0f, Vector3f(1, -2, 0.5f).normalized()));
  auto with_sensor = [&](schema::SkeletonFrame f, const Quaternionf& body_turn) {
    f.joints[0].orientation = flip(Eigen::Matrix3f((body_turn * sensor_rest).toRotationMatrix()));  // camera space
    return f;
  };
  const Quaternionf q0(Eigen::AngleAxisf(0.5f, Vector3f::UnitY()));
  const Quaternionf q1(Eigen::AngleAxisf(0.9f, Vector3f(0.3f, 1, 0).normalized()));
  const Quaternionf q2(Eigen::AngleAxisf(-0.4f, Vector3f(0, 1, 0.2f).normalized()));
  // Calibration at a frame that is not the bind pose: the torso frame's rotation, q0.
  RetargetedPose pose = r.retarget(with_sensor(frame_from_avatar(turned(q0)), q0), 0.0);
  EXPECT_LT(angle_degrees(pose.global[0], q0), 1e-3f);
  // Positions say q0, the sensor says q1: the sensor wins.
  pose = r.retarget(with_sensor(frame_from_avatar(turned(q0)), q1), 0.1);
  EXPECT_LT(angle_degrees(pose.global[0], q1), 1e-3f);
  EXPECT_LT(angle_degrees(pose.local[0], q1), 1e-3f);
  // No orientation: the torso frame.
  pose = r.retarget(frame_from_avatar(turned(q2)), 0.2);
  EXPECT_LT(angle_degrees(pose.global[0], q2), 1e-3f);
  // Hips, shoulders and neck unseen (no torso frame), the sensor good: the sensor, not held.
  schema::SkeletonFrame f = with_sensor(frame_from_avatar(turned(q0)), q2);
  for (Joint j : {Joint::kNeck, Joint::kLeftHip, Joint::kRightHip, Joint::kLeftShoulder, Joint::kRightShoulder}) f.joints[at(j)].confidence = 0;
  pose = r.retarget(f, 0.3);
  EXPECT_FALSE(pose.held[0]);
  EXPECT_LT(angle_degrees(pose.global[0], q2), 1e-3f);
  // Neither: the root holds its last rotation.
  f.joints[0].orientation.reset();
  pose = r.retarget(f, 0.4);
  EXPECT_TRUE(pose.held[0]);
  EXPECT_LT(angle_degrees(pose.global[0], q2), 1e-3f);
  // A sensor orientation that is not a rotation is ignored.
  f = frame_from_avatar(turned(q1));
  f.joints[0].orientation = Eigen::Matrix3f::Identity() * 2.0f;
  pose = r.retarget(f, 0.5);
  EXPECT_LT(angle_degrees(pose.global[0], q1), 1e-3f);
  // reset() forgets the calibration: the next frame calibrates anew.
  r.reset();
  pose = r.retarget(with_sensor(frame_from_avatar(turned(q2)), q1), 0.6);
  EXPECT_LT(angle_degrees(pose.global[0], q2), 1e-3f);
}

}  // namespace
}  // namespace avateer::avatar
