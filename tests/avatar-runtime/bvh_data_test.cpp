// The BVH reader and forward kinematics on the shared real clips (../shared/data/body/bvh/):
// CMU subject 131 (cmu_131/) and 12 Bandai Namco clips (bandai_namco/). Expected counts and frame
// times are read off the files' own headers (e.g. "Frames: 994", "Frame Time: .0083333") and
// body-notes.md; the hand-derived numbers say in a comment which rows they come from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/bvh.h"
#include "avateer/avatar_runtime/bvh_kinematics.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

BvhMotion load(const std::filesystem::path& path, double metres_per_unit) {
  Result<BvhMotion> r = read_bvh(path, {.metres_per_unit = metres_per_unit});
  EXPECT_TRUE(r.ok()) << r.error().message();
  return r.ok() ? r.value() : BvhMotion{};
}

int joint(const BvhMotion& m, const std::string& name) {
  const auto j = m.find_joint(name);
  EXPECT_TRUE(j.has_value()) << "no joint " << name;
  return j.value_or(0);
}

// The rotation channels of a joint as letters, e.g. "ZXY".
std::string rotation_order(const BvhJoint& j) {
  std::string s;
  for (BvhChannel c : j.channels) {
    if (is_rotation(c)) s += to_string(c)[0];
  }
  return s;
}

// The lowest point (joints and End Sites) of a pose, and the joint it belongs to.
std::pair<double, int> lowest_point(const BvhMotion& m, const Pose& p) {
  const auto ends = end_site_positions(m, p);
  std::pair<double, int> low{1e300, -1};
  for (int j = 0; j < p.joint_count(); ++j) {
    low = std::min(low, std::pair<double, int>{p.positions[j].y(), j});
    if (ends[j]) low = std::min(low, std::pair<double, int>{ends[j]->y(), j});
  }
  return low;
}

const std::vector<std::pair<std::string, int>> kBandaiClips = {
    // body-notes.md table, = each file's "Frames:"
    {"dataset-1_walk_normal_001.bvh", 195},
    {"dataset-1_bye_normal_001.bvh", 111},
    {"dataset-1_byebye_normal_001.bvh", 121},
    {"dataset-1_kick_normal_001.bvh", 358},
    {"dataset-1_punch_normal_001.bvh", 224},
    {"dataset-1_run_normal_001.bvh", 24},
    {"dataset-1_dance-short_normal_001.bvh", 1901},
    {"dataset-2_walk_normal_001.bvh", 273},
    {"dataset-2_walk-turn-left_normal_001.bvh", 102},
    {"dataset-2_wave-right-hand_normal_001.bvh", 187},
    {"dataset-2_wave-both-hands_normal_001.bvh", 201},
    {"dataset-2_raise-up-both-hands_normal_001.bvh", 51},
};

TEST(BvhData, EveryClipLoadsAndPosesFinitely) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".bvh") files.push_back(e.path());
  }
  // Every .bvh anywhere under body/bvh must load and pose (new clips included); the counts are
  // pinned per named subfolder only, as at least the clips its README lists.
  std::map<std::string, int> per_folder;
  for (const auto& f : files) per_folder[f.parent_path().filename().string()] += 1;
  EXPECT_GE(per_folder["cmu_131"], 3);
  EXPECT_GE(per_folder["bandai_namco"], 12);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const Result<BvhMotion> r = read_bvh(f);  // file units
    ASSERT_TRUE(r.ok()) << r.error().message();
    const BvhMotion& m = r.value();
    EXPECT_GT(m.frame_count, 0);
    Pose p;
    for (int i = 0; i < m.frame_count; ++i) {
      pose_at(m, i, p);
      for (int j = 0; j < p.joint_count(); ++j) ASSERT_TRUE(p.positions[j].allFinite() && p.rotations[j].allFinite());
    }
  }
}

TEST(BvhData, CmuHeadersJointsAndRotationOrders) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/cmu_131");
  // "Frames:" and "Frame Time:" of each file: .0083333 s (120 fps) in the originals, 0.008333 in
  // the scaled copy, which holds one frame more.
  const std::map<std::string, std::pair<int, double>> expected = {
      {"131_01.bvh", {994, 0.0083333}}, {"131_03.bvh", {1102, 0.0083333}}, {"scaled_131_01.bvh", {995, 0.008333}}};
  for (const auto& [name, header] : expected) {
    SCOPED_TRACE(name);
    const BvhMotion m = load(dir / name, 1.0);
    EXPECT_EQ(m.frame_count, header.first);
    EXPECT_DOUBLE_EQ(m.frame_time, header.second);
    EXPECT_EQ(std::lround(1.0 / m.frame_time), 120);
    ASSERT_EQ(m.joints.size(), 31u);
    EXPECT_EQ(m.joints[0].name, "Hips");
    EXPECT_EQ(m.joints[0].parent, std::nullopt);
    for (std::size_t j = 1; j < m.joints.size(); ++j) EXPECT_TRUE(m.joints[j].parent.has_value());
    // Only the root has 6 channels (6 + 30 x 3 = 96); 12 arm/hand joints rotate ZXY, 19 ZYX.
    EXPECT_EQ(m.channel_count, 96);
    EXPECT_EQ(m.joints[0].channels.size(), 6u);
    int zxy = 0, zyx = 0;
    for (const BvhJoint& j : m.joints) {
      zxy += rotation_order(j) == "ZXY";
      zyx += rotation_order(j) == "ZYX";
    }
    EXPECT_EQ(zxy, 12);
    EXPECT_EQ(zyx, 19);
    EXPECT_EQ(rotation_order(m.joints[joint(m, "LeftElbow")]), "ZXY");
    EXPECT_EQ(rotation_order(m.joints[joint(m, "LeftKnee")]), "ZYX");
  }
}

TEST(BvhData, CmuScaledFileIsTheOriginalInMetres) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/cmu_131");
  const BvhMotion units = load(dir / "131_01.bvh", 1.0);
  const BvhMotion scaled = load(dir / "scaled_131_01.bvh", 1.0);
  ASSERT_EQ(units.joints.size(), scaled.joints.size());
  // The factor: least squares over every OFFSET and End Site component, scaled ≈ k x original.
  double ab = 0, aa = 0;
  for (std::size_t j = 0; j < units.joints.size(); ++j) {
    EXPECT_EQ(units.joints[j].name, scaled.joints[j].name);
    ab += units.joints[j].offset.dot(scaled.joints[j].offset);
    aa += units.joints[j].offset.squaredNorm();
    if (units.joints[j].end_site) {
      ab += units.joints[j].end_site->dot(*scaled.joints[j].end_site);
      aa += units.joints[j].end_site->squaredNorm();
    }
  }
  const double k = ab / aa;
  // The scaled file prints 6 decimals (1 micrometre), so k matches 0.0254 / 0.45 to about 1e-5.
  EXPECT_NEAR(k / kCmuMetresPerUnit, 1.0, 2e-5) << "k = " << k;

  // FK of the original read with kCmuMetresPerUnit equals FK of the metre file, frame by frame
  // (scaled frame i = original frame i; its extra last frame repeats frame 993). Measured maximum
  // difference: 1.9e-5 m, from the 6-decimal rounding of the scaled offsets.
  const BvhMotion metres = load(dir / "131_01.bvh", kCmuMetresPerUnit);
  double worst = 0, worst_rotation = 0;
  for (int f = 0; f < metres.frame_count; ++f) {
    const Pose a = pose_at(metres, f);
    const Pose b = pose_at(scaled, f);
    for (int j = 0; j < a.joint_count(); ++j) {
      worst = std::max(worst, (a.positions[j] - b.positions[j]).norm());
      worst_rotation = std::max(worst_rotation, (a.rotations[j] - b.rotations[j]).norm());
    }
  }
  EXPECT_LT(worst, 1e-4) << "metres";
  // Rotations agree to 1e-3 (Frobenius norm, about 0.06 degrees). The scaled file re-derived some
  // Euler triples: RThumb at frame 814 is (Z, X, Y) = (-83.8848, -77.676, -96.2847) in the original
  // and the equivalent (96.112264, -102.318351, 83.71825) = (z + 180, -180 - x, y + 180), give or
  // take 0.006 degrees of re-export rounding (measured: 2.0e-4). That two different triples give
  // the same matrix checks the intrinsic Z * X * Y convention too.
  EXPECT_LT(worst_rotation, 1e-3);
  const auto last = scaled.frame(994), before = scaled.frame(993);
  EXPECT_TRUE(std::equal(last.begin(), last.end(), before.begin()));
}

TEST(BvhData, CmuRestPoseIsUprightWithYUp) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/cmu_131");
  const BvhMotion m = load(dir / "131_01.bvh", kCmuMetresPerUnit);
  const Pose rest = rest_pose(m);
  const int hips = joint(m, "Hips"), head = joint(m, "Head");
  EXPECT_EQ(rest.positions[hips], Eigen::Vector3d::Zero());  // the root OFFSET is 0 0 0
  // Head above the hips, feet below, and the head nearly straight above (Y is up).
  EXPECT_GT(rest.positions[head].y() - rest.positions[hips].y(), 0.3);
  EXPECT_LT(std::hypot(rest.positions[head].x(), rest.positions[head].z()), 0.05);
  EXPECT_LT(rest.positions[joint(m, "LeftToe")].y(), -0.7);
  EXPECT_LT(rest.positions[joint(m, "RightToe")].y(), -0.7);
  // "Left" is the performer's left: in the rest pose the left hip and shoulder are at +X.
  EXPECT_GT(rest.positions[joint(m, "LeftHip")].x(), 0.0);
  EXPECT_LT(rest.positions[joint(m, "RightHip")].x(), 0.0);
  EXPECT_GT(rest.positions[joint(m, "LeftShoulder")].x(), 0.0);
  EXPECT_LT(rest.positions[joint(m, "RightShoulder")].x(), 0.0);
}

TEST(BvhData, CmuWalkMovesSeveralMetresWithFeetOnTheGround) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/cmu_131");
  const BvhMotion m = load(dir / "131_01.bvh", kCmuMetresPerUnit);
  const int hips = joint(m, "Hips"), head = joint(m, "Head");
  // The root has no parent and OFFSET 0, so its FK position is its position channels x k. The
  // first row starts "5.2300 16.9002 -33.8986", the last "2.2348 16.0803 11.9624": a horizontal
  // move of hypot(2.2348 - 5.23, 11.9624 + 33.8986) = 45.9587 units = 2.5941 m.
  const Eigen::Vector3d start = pose_at(m, 0).positions[hips];
  const Eigen::Vector3d end = pose_at(m, m.frame_count - 1).positions[hips];
  EXPECT_NEAR(start.x(), 5.23 * kCmuMetresPerUnit, 1e-12);
  EXPECT_NEAR(std::hypot(end.x() - start.x(), end.z() - start.z()), 2.5941, 1e-4);
  double path = 0.0;
  Eigen::Vector3d previous = start;
  for (int f = 0; f < m.frame_count; ++f) {
    const Pose p = pose_at(m, f);
    const Eigen::Vector3d h = p.positions[hips];
    path += std::hypot(h.x() - previous.x(), h.z() - previous.z());
    previous = h;
    // Upright in every frame, and the lowest point of the body is a toe (joint or End Site) within
    // 10 cm of the floor y = 0 (measured: -2.3 to 8.0 cm).
    EXPECT_GT(p.positions[head].y() - h.y(), 0.2) << "frame " << f;
    const auto [low, who] = lowest_point(m, p);
    EXPECT_GT(low, -0.05) << "frame " << f;
    EXPECT_LT(low, 0.10) << "frame " << f;
    EXPECT_TRUE(m.joints[who].name == "LeftToe" || m.joints[who].name == "RightToe") << "frame " << f << ": lowest is " << m.joints[who].name;
  }
  EXPECT_GT(path, 4.0);  // the hips' horizontal path: 4.53 m measured
}

TEST(BvhData, CmuHopLeavesTheGroundAndLands) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/cmu_131");
  const BvhMotion m = load(dir / "131_03.bvh", kCmuMetresPerUnit);
  std::vector<double> lows;
  for (int f = 0; f < m.frame_count; ++f) lows.push_back(lowest_point(m, pose_at(m, f)).first);
  std::sort(lows.begin(), lows.end());
  EXPECT_GT(lows.front(), -0.05);
  EXPECT_LT(lows[lows.size() / 2], 0.10);  // standing most of the time (median 6.6 cm)
  EXPECT_GT(lows.back(), 0.15);            // in the air at the top of a hop (26 cm)
  EXPECT_LT(lows.back(), 0.60);
}

TEST(BvhData, BandaiHeadersJointsAndChannels) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/bandai_namco");
  const std::vector<std::string> names = {// body-notes.md §1a, in file order
                                          "joint_Root", "Hips",   "Spine",      "Chest",      "Neck",       "Head",   "Shoulder_L", "UpperArm_L",
                                          "LowerArm_L", "Hand_L", "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R", "UpperLeg_L", "LowerLeg_L",
                                          "Foot_L",     "Toes_L", "UpperLeg_R", "LowerLeg_R", "Foot_R",     "Toes_R"};
  const std::vector<BvhChannel> six = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition,
                                       BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation};
  for (const auto& [file, frames] : kBandaiClips) {
    SCOPED_TRACE(file);
    const BvhMotion m = load(dir / file, kCentimetre);
    EXPECT_EQ(m.frame_count, frames);
    EXPECT_DOUBLE_EQ(m.frame_time, 0.0333333);  // "Frame Time:\t0.0333333"
    EXPECT_EQ(std::lround(1.0 / m.frame_time), 30);
    ASSERT_EQ(m.joints.size(), names.size());
    for (std::size_t j = 0; j < names.size(); ++j) {
      EXPECT_EQ(m.joints[j].name, names[j]);
      EXPECT_EQ(m.joints[j].channels, six);
    }
    EXPECT_EQ(m.channel_count, 132);
    // End Sites on exactly Head, Hand_L/R and Toes_L/R. Their OFFSETs are 0 0 0 in 9 files but
    // (10 | 5 | -5 | 5 | -5) 0 0 cm in dataset-1 bye, byebye and run: along local X, at most 10 cm.
    int end_sites = 0;
    for (const BvhJoint& j : m.joints) {
      if (!j.end_site) continue;
      ++end_sites;
      const bool expected = j.name == "Head" || j.name == "Hand_L" || j.name == "Hand_R" || j.name == "Toes_L" || j.name == "Toes_R";
      EXPECT_TRUE(expected) << j.name;
      EXPECT_EQ(j.end_site->y(), 0.0) << j.name;
      EXPECT_EQ(j.end_site->z(), 0.0) << j.name;
      EXPECT_LE(std::abs(j.end_site->x()), 0.10 + 1e-12) << j.name;
    }
    EXPECT_EQ(end_sites, 5);
    // Every file's Spine OFFSET is 15.7357 0 0 (cm; bones along local X). The Hips OFFSET differs
    // per file (e.g. 0 93.9241 -3 in the walk, -11.2566 91.3362 32.6117 in the dance), but its
    // height is always 91.3 to 94.0 cm.
    EXPECT_NEAR((m.joints[2].offset - Eigen::Vector3d(0.157357, 0, 0)).norm(), 0.0, 1e-12);
    EXPECT_GT(m.joints[1].offset.y(), 0.91);
    EXPECT_LT(m.joints[1].offset.y(), 0.95);
  }
}

TEST(BvhData, BandaiPositionChannelsHoldTheOffsetAndHipsCarryTheTranslation) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/bandai_namco");
  const BvhMotion m = load(dir / "dataset-1_walk_normal_001.bvh", kCentimetre);
  // joint_Root's channels are 0 in every frame; every joint below Hips repeats its OFFSET in its
  // position channels (so they replace the OFFSET, bvh_kinematics.h; adding would double bones).
  for (int f = 0; f < m.frame_count; ++f) {
    const auto row = m.frame(f);
    for (int c = 0; c < 6; ++c) ASSERT_EQ(row[c], 0.0) << "frame " << f;
    for (std::size_t j = 2; j < m.joints.size(); ++j) {
      for (int a = 0; a < 3; ++a) {
        ASSERT_NEAR(row[m.joints[j].first_column + a], m.joints[j].offset[a], 1e-6) << m.joints[j].name;
      }
    }
  }
  // Hips' FK position is its position channels / 100. Its Zposition is -407.123 in the first row
  // and 400.425 in the last: it walks 8.07548 m along +Z, at hip height (Yposition 90.2704 → 0.90 m).
  const int hips = joint(m, "Hips");
  const Pose first = pose_at(m, 0), last = pose_at(m, m.frame_count - 1);
  EXPECT_NEAR(first.positions[hips].y(), 0.902704, 1e-9);
  EXPECT_NEAR(last.positions[hips].z() - first.positions[hips].z(), 8.07548, 1e-9);
}

TEST(BvhData, BandaiSkeletonsStandUprightOnTheFloor) {
  AVATEER_REQUIRE_DATA(dir, "body/bvh/bandai_namco");
  for (const auto& [file, frames] : kBandaiClips) {
    SCOPED_TRACE(file);
    const BvhMotion m = load(dir / file, kCentimetre);
    const int hips = joint(m, "Hips"), head = joint(m, "Head");
    // The rest pose is not upright: bones lie along each joint's local X, so with every rotation
    // at zero the spine points along world +X (body-notes.md).
    const Pose rest = rest_pose(m);
    EXPECT_GT(rest.positions[head].x() - rest.positions[hips].x(), 0.4);
    EXPECT_LT(std::abs(rest.positions[head].y() - rest.positions[hips].y()), 0.01);
    // In the captured frames it stands: the head is above the hips in every frame, by 40 cm or
    // more in the first; every point stays within 15 m of the origin.
    EXPECT_GT(pose_at(m, 0).positions[head].y() - pose_at(m, 0).positions[hips].y(), 0.4);
    const bool walks = file.find("walk") != std::string::npos;
    for (int f = 0; f < m.frame_count; ++f) {
      const Pose p = pose_at(m, f);
      ASSERT_GT(p.positions[head].y(), p.positions[hips].y()) << "frame " << f;
      for (const auto& x : p.positions) ASSERT_LT(x.norm(), 15.0) << "frame " << f;
      // In the walks the lowest foot joint stays within 10 cm of the floor (measured 3.4-6 cm).
      if (walks) {
        double foot = 1e300;
        for (const char* name : {"Foot_L", "Foot_R", "Toes_L", "Toes_R"}) foot = std::min(foot, p.positions[joint(m, name)].y());
        ASSERT_GT(foot, 0.0) << "frame " << f;
        ASSERT_LT(foot, 0.10) << "frame " << f;
      }
    }
  }
}

}  // namespace
}  // namespace avateer::avatar
