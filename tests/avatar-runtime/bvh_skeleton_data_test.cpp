// bvh_skeleton.h on every shared BVH clip (../shared/data/body/bvh: CMU 131 and Bandai Namco):
// the unit guess, 17 finite joints in every frame, the head above the torso, the person's left
// shoulder on the person's left (from the way the feet point), rigid bones of constant length.
// Prints the figures it measures (units, facing, bone-length spread) on stdout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "avateer/avatar_runtime/bvh_kinematics.h"
#include "avateer/avatar_runtime/bvh_skeleton.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

namespace fs = std::filesystem;
using schema::SkeletonJoint;

struct Clip {
  std::string file;
  std::string unit;  // the guess expected
  std::string toe_left, toe_right;
};

const std::vector<Clip> kClips = {
    {"cmu_131/131_01.bvh", "CMU unit", "LeftToe", "RightToe"},
    {"cmu_131/131_03.bvh", "CMU unit", "LeftToe", "RightToe"},
    {"cmu_131/scaled_131_01.bvh", "m", "LeftToe", "RightToe"},
    {"bandai_namco/dataset-1_walk_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-1_bye_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-1_byebye_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-1_kick_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-1_punch_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-1_run_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-1_dance-short_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-2_walk_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-2_walk-turn-left_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-2_wave-right-hand_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-2_wave-both-hands_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
    {"bandai_namco/dataset-2_raise-up-both-hands_normal_001.bvh", "cm", "Toes_L", "Toes_R"},
};

// Whether the distance between BVH joints a and b is fixed by the hierarchy whatever the
// rotations: every non-zero offset on the path between them hangs directly from their common
// ancestor, or there is only one.
bool rigid(const BvhMotion& m, int a, int b) {
  auto ancestors = [&](int j) {
    std::vector<int> up{j};
    while (m.joints[static_cast<std::size_t>(up.back())].parent) up.push_back(*m.joints[static_cast<std::size_t>(up.back())].parent);
    return up;
  };
  const auto ua = ancestors(a), ub = ancestors(b);
  const std::set<int> sb(ub.begin(), ub.end());
  int lca = -1;
  for (int j : ua) {
    if (sb.count(j)) {
      lca = j;
      break;
    }
  }
  std::vector<int> moving;  // joints on the path whose offset is not zero
  for (const auto* up : {&ua, &ub}) {
    for (int j : *up) {
      if (j == lca) break;
      if (m.joints[static_cast<std::size_t>(j)].offset.norm() > 1e-9) moving.push_back(j);
    }
  }
  if (moving.size() <= 1) return true;
  for (int j : moving) {
    if (m.joints[static_cast<std::size_t>(j)].parent != lca) return false;
  }
  return moving.size() == 2;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  const double mu = mean(v);
  double s = 0;
  for (double x : v) s += (x - mu) * (x - mu);
  return v.size() > 1 ? std::sqrt(s / static_cast<double>(v.size())) : 0;
}

TEST(BvhSkeletonData, EveryClipConvertsAndKeepsItsShape) {
  AVATEER_REQUIRE_DATA(root, "body/bvh");
  for (const Clip& c : kClips) {
    SCOPED_TRACE(c.file);
    const fs::path path = root / c.file;
    auto clip = read_bvh_skeleton(path);
    ASSERT_TRUE(clip) << clip.error().message();
    EXPECT_EQ(clip->units.unit, c.unit) << clip->units.reason;
    auto motion = read_bvh(path);  // file units, for the hierarchy and the toes
    ASSERT_TRUE(motion);
    const int toe_l = motion->find_joint(c.toe_left).value_or(-1), toe_r = motion->find_joint(c.toe_right).value_or(-1);
    ASSERT_GE(toe_l, 0);
    ASSERT_GE(toe_r, 0);
    ASSERT_EQ(static_cast<int>(clip->frames.size()), motion->frame_count);

    std::size_t head_above = 0, left_ok = 0;
    Eigen::Vector3d facing0 = Eigen::Vector3d::Zero();
    std::vector<std::vector<double>> lengths(schema::kSkeletonJointCount);
    Pose pose;
    for (std::size_t f = 0; f < clip->frames.size(); ++f) {
      const schema::SkeletonFrame& s = clip->frames[f];
      ASSERT_TRUE(check_skeleton(s, c.file).ok()) << "frame " << f << ": " << check_skeleton(s, c.file).error().message();
      for (const auto& j : s.joints) ASSERT_TRUE(j.orientation && j.confidence == 1.0f) << "frame " << f;
      const auto at = [&](SkeletonJoint j) { return s.joints[static_cast<int>(j)].position.cast<double>(); };
      head_above += at(SkeletonJoint::kHead).y() > at(SkeletonJoint::kTorso).y();
      // Forward: where the feet point (ankle to toe, both feet, horizontal). Left = up x forward.
      pose_at(*motion, static_cast<int>(f), pose);
      const int ankle_l = clip->joint_map[SkeletonJoint::kLeftFoot]->index, ankle_r = clip->joint_map[SkeletonJoint::kRightFoot]->index;
      Eigen::Vector3d fwd = (pose.positions[static_cast<std::size_t>(toe_l)] - pose.positions[static_cast<std::size_t>(ankle_l)]) +
                            (pose.positions[static_cast<std::size_t>(toe_r)] - pose.positions[static_cast<std::size_t>(ankle_r)]);
      fwd.y() = 0;
      fwd.normalize();
      if (f == 0) facing0 = fwd;
      const Eigen::Vector3d left = Eigen::Vector3d::UnitY().cross(fwd);
      left_ok += (at(SkeletonJoint::kLeftShoulder) - at(SkeletonJoint::kRightShoulder)).dot(left) > 0 &&
                 (at(SkeletonJoint::kLeftHip) - at(SkeletonJoint::kRightHip)).dot(left) > 0;
      for (int i = 1; i < schema::kSkeletonJointCount; ++i) {
        const int p = static_cast<int>(*schema::joint_parent(static_cast<SkeletonJoint>(i)));
        lengths[static_cast<std::size_t>(i)].push_back((s.joints[i].position - s.joints[p].position).cast<double>().norm());
      }
    }
    const double n = static_cast<double>(clip->frames.size());
    EXPECT_EQ(head_above, clip->frames.size()) << "head above the torso in " << head_above << " of " << n << " frames";
    EXPECT_GE(static_cast<double>(left_ok), 0.9 * n) << "left shoulder and hip on the person's left in " << left_ok << " of " << n;

    // Bone lengths: the bones that are one rigid piece of the BVH skeleton keep their length to
    // 1e-4 (relative); the others span bending joints (the spine, the neck) and are reported.
    double max_rigid = 0, max_other = 0;
    std::string worst_other;
    for (int i = 1; i < schema::kSkeletonJointCount; ++i) {
      const auto& l = lengths[static_cast<std::size_t>(i)];
      const int p = static_cast<int>(*schema::joint_parent(static_cast<SkeletonJoint>(i)));
      const double mu = mean(l);
      const double rel = mu > 1e-6 ? stddev(l) / mu : 0.0;
      const int a = clip->joint_map.joints[static_cast<std::size_t>(p)]->index, b = clip->joint_map.joints[static_cast<std::size_t>(i)]->index;
      if (rigid(*motion, a, b)) {
        EXPECT_LT(rel, 1e-4) << schema::joint_name(static_cast<SkeletonJoint>(p)) << "-" << schema::joint_name(static_cast<SkeletonJoint>(i));
        max_rigid = std::max(max_rigid, rel);
      } else if (rel > max_other) {
        max_other = rel;
        worst_other = std::string(schema::joint_name(static_cast<SkeletonJoint>(p))) + "-" + schema::joint_name(static_cast<SkeletonJoint>(i));
      }
    }
    std::printf(
        "[bvh] %-52s %5zu frames  %-8s extent %7.2f units  facing(frame 0) %+.2f %+.2f %+.2f  head>torso %.3f  left ok %.3f  "
        "bone rel std: rigid max %.1e, spanning max %.4f (%s)\n",
        c.file.c_str(), clip->frames.size(), clip->units.unit.c_str(), clip->units.extent_units, facing0.x(), facing0.y(), facing0.z(),
        static_cast<double>(head_above) / n, static_cast<double>(left_ok) / n, max_rigid, max_other, worst_other.c_str());
  }
}

}  // namespace
}  // namespace avateer::avatar
