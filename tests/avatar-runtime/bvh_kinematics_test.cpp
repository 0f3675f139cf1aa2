// Forward kinematics of BVH motions against poses computed by hand. Notation in the comments:
// Rz(90) maps +X to +Y and +Y to -X; Rx(90) maps +Y to +Z and +Z to -Y; Ry(90) maps +Z to +X and
// +X to -Z (right-handed rotations, bvh_kinematics.h).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "avateer/avatar_runtime/bvh.h"
#include "avateer/avatar_runtime/bvh_kinematics.h"
#include "bvh_fixtures.h"

namespace avateer::avatar {
namespace {

using testing::kChainBvh;
using testing::replaced;

constexpr double kTol = 1e-12;

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = kTol) {
  EXPECT_LT((a - b).norm(), tol) << "got (" << a.transpose() << "), expected (" << b.transpose() << ")";
}
void expect_near_matrix(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double tol = kTol) {
  EXPECT_LT((a - b).norm(), tol) << "got\n" << a << "\nexpected\n" << b;
}

BvhMotion parse(const std::string& text, const BvhReadOptions& options = {}) {
  Result<BvhMotion> r = parse_bvh(text, "test.bvh", options);
  EXPECT_TRUE(r.ok()) << r.error().message();
  return r.ok() ? r.value() : BvhMotion{};
}

TEST(BvhKinematics, ChainWithSpineRotated90DegreesAboutZ) {
  const BvhMotion m = parse(std::string(kChainBvh));
  // Frame 0, all channels zero: offsets add up along +Y. Hips (0,0,0), Spine (0,2,0),
  // Head (0,2+3,0) = (0,5,0), the Head's End Site (0,5+1,0) = (0,6,0).
  const Pose p0 = pose_at(m, 0);
  expect_near(p0.positions[0], {0, 0, 0});
  expect_near(p0.positions[1], {0, 2, 0});
  expect_near(p0.positions[2], {0, 5, 0});
  expect_near(*end_site_positions(m, p0)[2], {0, 6, 0});
  // Frame 1: Hips moved to (1,0,0); Spine Zrotation 90.
  //   Spine = Hips + I * (0,2,0)            = (1,2,0); R_spine = Rz(90)
  //   Head  = Spine + Rz(90) * (0,3,0)      = (1,2,0) + (-3,0,0) = (-2,2,0); R_head = Rz(90)
  //   End   = Head + Rz(90) * (0,1,0)       = (-2,2,0) + (-1,0,0) = (-3,2,0)
  const Pose p1 = pose_at(m, 1);
  expect_near(p1.positions[0], {1, 0, 0});
  expect_near(p1.positions[1], {1, 2, 0});
  expect_near(p1.positions[2], {-2, 2, 0});
  const auto ends = end_site_positions(m, p1);
  EXPECT_FALSE(ends[0].has_value());
  EXPECT_FALSE(ends[1].has_value());
  expect_near(*ends[2], {-3, 2, 0});
  Eigen::Matrix3d rz90;
  rz90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // columns: X → (0,1,0), Y → (-1,0,0), Z → Z
  expect_near_matrix(p1.rotations[0], Eigen::Matrix3d::Identity());
  expect_near_matrix(p1.rotations[1], rz90);
  expect_near_matrix(p1.rotations[2], rz90);
}

TEST(BvhKinematics, MetresPerUnitScalesPositionsOnly) {
  // The same chain read with 0.5 m per unit: every position of frame 1 is halved, rotations equal.
  const BvhMotion m = parse(std::string(kChainBvh), {.metres_per_unit = 0.5});
  const Pose p1 = pose_at(m, 1);
  expect_near(p1.positions[0], {0.5, 0, 0});
  expect_near(p1.positions[1], {0.5, 1, 0});
  expect_near(p1.positions[2], {-1, 1, 0});
  expect_near(*end_site_positions(m, p1)[2], {-1.5, 1, 0});
  expect_near_matrix(p1.rotations[2], pose_at(parse(std::string(kChainBvh)), 1).rotations[2]);
}

// A root with three rotation channels in the given order, a child B at (1,0,0) without channels
// and B's End Site at (0,1,0) in B's frame.
std::string two_bone(const std::string& channel_names, const std::string& row) {
  return "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 " + channel_names +
         "\n JOINT B\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
         "MOTION\nFrames: 1\nFrame Time: 1\n" +
         row + "\n";
}

TEST(BvhKinematics, RotationOrderFollowsTheChannelList_ZXYversusXYZ) {
  // Both files rotate 90 degrees about Z and 90 about X (Y: 0); only the order differs.
  //
  // ZXY: R = Rz(90) * Rx(90) * Ry(0). Applied to B's offset (1,0,0): Rx leaves X alone, Rz takes
  //   it to (0,1,0). To the End Site offset (0,1,0): Rx takes Y to (0,0,1), Rz leaves Z alone.
  //   So B = (0,1,0), End = B + (0,0,1) = (0,1,1); R = [0 0 1; 1 0 0; 0 1 0].
  const BvhMotion zxy = parse(two_bone("Zrotation Xrotation Yrotation", "90 90 0"));
  const Pose a = pose_at(zxy, 0);
  Eigen::Matrix3d r_zxy;
  r_zxy << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  expect_near_matrix(a.rotations[0], r_zxy);
  expect_near(a.positions[1], {0, 1, 0});
  expect_near(*end_site_positions(zxy, a)[1], {0, 1, 1});
  //
  // XYZ: R = Rx(90) * Ry(0) * Rz(90). (1,0,0): Rz takes it to (0,1,0), Rx takes that to (0,0,1).
  //   (0,1,0): Rz takes it to (-1,0,0), Rx leaves X alone. So B = (0,0,1),
  //   End = (0,0,1) + (-1,0,0) = (-1,0,1); R = [0 -1 0; 0 0 -1; 1 0 0].
  const BvhMotion xyz = parse(two_bone("Xrotation Yrotation Zrotation", "90 0 90"));
  const Pose b = pose_at(xyz, 0);
  Eigen::Matrix3d r_xyz;
  r_xyz << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  expect_near_matrix(b.rotations[0], r_xyz);
  expect_near(b.positions[1], {0, 0, 1});
  expect_near(*end_site_positions(xyz, b)[1], {-1, 0, 1});
}

TEST(BvhKinematics, EachAxisTurnsRightHanded) {
  // One channel at a time, 30 degrees: (1,0,0) under Rz(30) is (cos 30, sin 30, 0); (0,1,0) under
  // Rx(30) is (0, cos 30, sin 30); (0,0,1) under Ry(30) is (sin 30, 0, cos 30).
  const double c = std::sqrt(3.0) / 2.0, s = 0.5;
  const Pose z = pose_at(parse(two_bone("Zrotation Xrotation Yrotation", "30 0 0")), 0);
  expect_near(z.positions[1], {c, s, 0});
  expect_near(Eigen::Vector3d(channel_rotation(BvhChannel::kXrotation, 30) * Eigen::Vector3d(0, 1, 0)), {0, c, s});
  expect_near(Eigen::Vector3d(channel_rotation(BvhChannel::kYrotation, 30) * Eigen::Vector3d(0, 0, 1)), {s, 0, c});
  // Ry(90) takes B's (1,0,0) to (0,0,-1).
  const Pose y = pose_at(parse(two_bone("Zrotation Xrotation Yrotation", "0 0 90")), 0);
  expect_near(y.positions[1], {0, 0, -1});
}

TEST(BvhKinematics, PositionChannelsReplaceTheOffset) {
  // Bandai-style: H has OFFSET (0,5,0) and position channels too. Row 0 repeats the offset in the
  // channels: H at (0,5,0) (not (0,10,0)). Row 1 sets them to (1,2,3): H at (1,2,3).
  // The End Site (1,0,0) follows H.
  const std::string text =
      "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT H\n {\n  OFFSET 0 5 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n"
      "0 0 0 0 0 0 0 5 0 0 0 0\n0 0 0 0 0 0 1 2 3 0 0 0\n";
  const BvhMotion m = parse(text);
  expect_near(pose_at(m, 0).positions[1], {0, 5, 0});
  const Pose p1 = pose_at(m, 1);
  expect_near(p1.positions[1], {1, 2, 3});
  expect_near(*end_site_positions(m, p1)[1], {2, 2, 3});
  // A single position channel replaces one component: OFFSET (4,5,6) with Yposition 7 → (4,7,6).
  const std::string partial =
      "HIERARCHY\nROOT R\n{\n OFFSET 4 5 6\n CHANNELS 2 Yposition Zrotation\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 1\n7 0\n";
  expect_near(pose_at(parse(partial), 0).positions[0], {4, 7, 6});
}

TEST(BvhKinematics, TranslationAppliesBeforeRotationWhateverTheChannelOrder) {
  // Root channels list the rotation first: Zrotation 90, then position (1,0,0). The root sits at
  // (1,0,0) in its parent's (the world's) frame; its child B (offset (1,0,0)) at
  // (1,0,0) + Rz(90) (1,0,0) = (1,1,0).
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 4 Zrotation Xposition Yposition Zposition\n"
      " JOINT B\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 1\n90 1 0 0\n";
  const Pose p = pose_at(parse(text), 0);
  expect_near(p.positions[0], {1, 0, 0});
  expect_near(p.positions[1], {1, 1, 0});
}

TEST(BvhKinematics, RestPoseSitsEveryJointAtItsOffsets) {
  // Bandai-style joint with position channels: the rest row carries its OFFSET (0,5,0) in the
  // position columns (6-8) and zeros elsewhere.
  const std::string text =
      "HIERARCHY\nROOT R\n{\n OFFSET 0 1 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
      " JOINT H\n {\n  OFFSET 0 5 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " }\n}\nMOTION\nFrames: 1\nFrame Time: 1\n10 20 30 9 9 9 40 50 60\n";
  const BvhMotion m = parse(text);
  EXPECT_EQ(rest_channels(m), (std::vector<double>{0, 0, 0, 0, 5, 0, 0, 0, 0}));
  const Pose rest = rest_pose(m);
  expect_near(rest.positions[0], {0, 1, 0});
  expect_near(rest.positions[1], {0, 6, 0});  // (0,1,0) + (0,5,0)
  expect_near_matrix(rest.rotations[1], Eigen::Matrix3d::Identity());
  // The chain's rest pose equals its all-zero frame 0 (the root OFFSET is zero).
  const BvhMotion chain = parse(std::string(kChainBvh));
  EXPECT_EQ(rest_pose(chain), pose_at(chain, 0));
}

TEST(BvhKinematics, SeveralRootsArePosedIndependently) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\n"
      "ROOT B\n{\n OFFSET 5 0 0\n CHANNELS 1 Zrotation\n JOINT C\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.5\n1 2 3 90\n";
  const Pose p = pose_at(parse(text), 0);
  expect_near(p.positions[0], {1, 2, 3});
  expect_near(p.positions[1], {5, 0, 0});
  expect_near(p.positions[2], {5, 1, 0});  // (5,0,0) + Rz(90) (1,0,0)
}

TEST(BvhKinematics, RotationsStayOrthonormalForArbitraryAngles) {
  const BvhMotion m = parse(two_bone("Yrotation Zrotation Xrotation", "-123.4 77.7 1000.5"));
  const Pose p = pose_at(m, 0);
  for (const Eigen::Matrix3d& r : p.rotations) {
    expect_near_matrix(r.transpose() * r, Eigen::Matrix3d::Identity(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
  // local_rotation is the product of the channel rotations in listed order.
  const Eigen::Matrix3d expected = channel_rotation(BvhChannel::kYrotation, -123.4) * channel_rotation(BvhChannel::kZrotation, 77.7) *
                                   channel_rotation(BvhChannel::kXrotation, 1000.5);
  expect_near_matrix(local_rotation(m, 0, m.frame(0)), expected);
  expect_near_matrix(p.rotations[0], expected);
}

TEST(BvhKinematics, ReusedPoseEqualsReturnedPose) {
  const BvhMotion m = parse(std::string(kChainBvh));
  Pose reused;
  for (int f = 0; f < m.frame_count; ++f) {
    pose_at(m, f, reused);
    EXPECT_EQ(reused, pose_at(m, f));
  }
}

TEST(BvhKinematics, FrameAtTimeRoundsAndClamps) {
  const BvhMotion m = parse(std::string(kChainBvh));  // 2 frames of 0.04 s
  EXPECT_EQ(frame_at_time(m, 0.0), 0);
  EXPECT_EQ(frame_at_time(m, 0.019), 0);
  EXPECT_EQ(frame_at_time(m, 0.021), 1);
  EXPECT_EQ(frame_at_time(m, 100.0), 1);
  EXPECT_EQ(frame_at_time(m, -1.0), 0);
  EXPECT_EQ(frame_at_time(m, std::nan("")), 0);
  EXPECT_EQ(frame_at_time(m, 1e300), 1);
}

TEST(BvhKinematicsDeathTest, FrameOutOfRangeIsAProgrammerError) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const BvhMotion m = parse(std::string(kChainBvh));
  EXPECT_DEATH((void)pose_at(m, 2), "frame 2 is outside \\[0, 2\\)");
  const std::vector<double> short_row(5, 0.0);
  EXPECT_DEATH((void)pose_from_channels(m, short_row), "row has 5 values, the motion has 12 channels");
}

}  // namespace
}  // namespace avateer::avatar
