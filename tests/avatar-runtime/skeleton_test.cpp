// skeleton.h: mirror, collars, checks and joint-map files, on hand-made frames and texts.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "avateer/avatar_runtime/skeleton.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonFrame;
using schema::SkeletonJoint;

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

SkeletonFrame random_frame(unsigned seed, bool orientations) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  SkeletonFrame f;
  f.user = "alice";
  f.sequence = 7;
  f.capture_time_ns = 123456789;
  for (auto& j : f.joints) {
    j.position = {u(rng), u(rng) + 1.0f, u(rng) + 2.5f};
    j.confidence = 0.5f + 0.5f * u(rng);
    if (orientations) {
      j.orientation = Eigen::Quaternionf(Eigen::Vector4f(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    }
  }
  return f;
}

TEST(Skeleton, MirrorJointSwapsSidesOnly) {
  EXPECT_EQ(mirror_joint(SkeletonJoint::kTorso), SkeletonJoint::kTorso);
  EXPECT_EQ(mirror_joint(SkeletonJoint::kNeck), SkeletonJoint::kNeck);
  EXPECT_EQ(mirror_joint(SkeletonJoint::kHead), SkeletonJoint::kHead);
  EXPECT_EQ(mirror_joint(SkeletonJoint::kLeftCollar), SkeletonJoint::kRightCollar);
  EXPECT_EQ(mirror_joint(SkeletonJoint::kRightWrist), SkeletonJoint::kLeftWrist);
  EXPECT_EQ(mirror_joint(SkeletonJoint::kLeftFoot), SkeletonJoint::kRightFoot);
  EXPECT_EQ(mirror_joint(SkeletonJoint::kRightHip), SkeletonJoint::kLeftHip);
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    const auto j = static_cast<SkeletonJoint>(i);
    EXPECT_EQ(mirror_joint(mirror_joint(j)), j);
    // Names agree: left_x <-> right_x.
    std::string n = schema::joint_name(j), m = schema::joint_name(mirror_joint(j));
    if (n.rfind("left_", 0) == 0) {
      EXPECT_EQ(m, "right_" + n.substr(5));
    } else if (n.rfind("right_", 0) == 0) {
      EXPECT_EQ(m, "left_" + n.substr(6));
    } else {
      EXPECT_EQ(m, n);
    }
  }
}

TEST(Skeleton, MirrorTwiceIsTheIdentity) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const SkeletonFrame f = random_frame(seed, seed % 2 == 0);
    EXPECT_EQ(mirror_skeleton(mirror_skeleton(f)), f) << seed;
  }
}

TEST(Skeleton, MirrorReflectsXAndSwapsSides) {
  const SkeletonFrame f = random_frame(3, true);
  const SkeletonFrame m = mirror_skeleton(f);
  EXPECT_EQ(m.user, f.user);
  EXPECT_EQ(m.sequence, f.sequence);
  EXPECT_EQ(m.capture_time_ns, f.capture_time_ns);
  const Eigen::Matrix3f s = Eigen::Vector3f(-1, 1, 1).asDiagonal();
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    const auto& a = f.joints[i];
    const auto& b = m.joints[static_cast<int>(mirror_joint(static_cast<SkeletonJoint>(i)))];
    EXPECT_EQ(b.position, Eigen::Vector3f(-a.position.x(), a.position.y(), a.position.z()));
    EXPECT_EQ(b.confidence, a.confidence);
    ASSERT_TRUE(b.orientation);
    EXPECT_NEAR(b.orientation->determinant(), 1.0f, 1e-5f);  // still a proper rotation
    EXPECT_TRUE((*b.orientation - s * *a.orientation * s).isZero(0));
  }
  // A yaw to the left (about +Y) becomes the same yaw to the right.
  SkeletonFrame yaw;
  yaw.joints[0].orientation = Eigen::AngleAxisf(0.5f, Eigen::Vector3f::UnitY()).toRotationMatrix();
  const auto mirrored = mirror_skeleton(yaw).joints[0].orientation;
  ASSERT_TRUE(mirrored);
  EXPECT_TRUE(mirrored->isApprox(Eigen::AngleAxisf(-0.5f, Eigen::Vector3f::UnitY()).toRotationMatrix(), 1e-6f));
}

TEST(Skeleton, CollarsSitAThirdOfTheWayFromTheNeckToTheShoulder) {
  SkeletonFrame f;
  f.joints[static_cast<int>(SkeletonJoint::kNeck)] = {{0, 1.5f, 2}, std::nullopt, 0.9f};
  f.joints[static_cast<int>(SkeletonJoint::kLeftShoulder)] = {{-0.18f, 1.44f, 2.03f}, std::nullopt, 0.6f};
  f.joints[static_cast<int>(SkeletonJoint::kRightShoulder)] = {{0.21f, 1.47f, 1.97f}, std::nullopt, 1.0f};
  f.joints[static_cast<int>(SkeletonJoint::kLeftCollar)].orientation = Eigen::Matrix3f::Identity();
  const SkeletonFrame c = synthesise_collars(f);
  const auto& lc = c.joints[static_cast<int>(SkeletonJoint::kLeftCollar)];
  const auto& rc = c.joints[static_cast<int>(SkeletonJoint::kRightCollar)];
  EXPECT_TRUE(lc.position.isApprox(Eigen::Vector3f(-0.06f, 1.48f, 2.01f), 1e-6f)) << lc.position.transpose();
  EXPECT_TRUE(rc.position.isApprox(Eigen::Vector3f(0.07f, 1.49f, 1.99f), 1e-6f)) << rc.position.transpose();
  EXPECT_EQ(lc.confidence, 0.6f);  // min(neck 0.9, shoulder 0.6)
  EXPECT_EQ(rc.confidence, 0.9f);
  EXPECT_FALSE(lc.orientation);
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    if (i != static_cast<int>(SkeletonJoint::kLeftCollar) && i != static_cast<int>(SkeletonJoint::kRightCollar)) {
      EXPECT_EQ(c.joints[i], f.joints[i]);
    }
  }
}

TEST(Skeleton, ChecksNameTheJointAndField) {
  SkeletonFrame f = random_frame(5, true);
  EXPECT_TRUE(is_finite(f));
  EXPECT_TRUE(check_skeleton(f, "src").ok());
  SkeletonFrame bad = f;
  bad.joints[5].position.y() = std::nanf("");
  EXPECT_FALSE(is_finite(bad));
  Status s = check_skeleton(bad, "src");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().source(), "src");
  EXPECT_EQ(s.error().field(), "joints[5] (left_elbow).position");
  bad = f;
  bad.joints[16].confidence = 1.5f;
  s = check_skeleton(bad, "src");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "joints[16] (right_foot).confidence");
  bad = f;
  bad.joints[0].orientation = Eigen::Matrix3f(Eigen::Vector3f(-1, 1, 1).asDiagonal());  // a reflection
  s = check_skeleton(bad, "src");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "joints[0] (torso).orientation");
}

TEST(Skeleton, JointNamesRoundTrip) {
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    const auto j = static_cast<SkeletonJoint>(i);
    EXPECT_EQ(joint_from_name(schema::joint_name(j)), j);
  }
  EXPECT_FALSE(joint_from_name("Left_Elbow"));
  EXPECT_FALSE(joint_from_name(""));
}

constexpr const char* kFullMap = R"({"torso": "Hips", "neck": "Neck", "head": "Head",
  "left_shoulder": "LeftArm", "left_elbow": "LeftForeArm", "left_wrist": "LeftHand",
  "right_shoulder": "RightArm", "right_elbow": "RightForeArm", "right_wrist": 17,
  "left_hip": "LeftUpLeg", "left_knee": "LeftLeg", "left_foot": "LeftFoot",
  "right_hip": "RightUpLeg", "right_knee": "RightLeg", "right_foot": "RightFoot",
  "left_collar": "LeftShoulder", "right_collar": null})";

TEST(JointMapFile, ReadsNamesIndicesAndNullCollars) {
  auto m = parse_joint_map(kFullMap, "map.json");
  ASSERT_TRUE(m) << m.error().message();
  EXPECT_EQ((*m)[SkeletonJoint::kTorso]->name, "Hips");
  EXPECT_EQ((*m)[SkeletonJoint::kLeftShoulder]->name, "LeftArm");
  EXPECT_EQ((*m)[SkeletonJoint::kRightWrist]->index, 17);
  EXPECT_EQ((*m)[SkeletonJoint::kRightWrist]->name, "");
  EXPECT_EQ((*m)[SkeletonJoint::kLeftCollar]->name, "LeftShoulder");
  EXPECT_FALSE((*m)[SkeletonJoint::kRightCollar]);
  EXPECT_TRUE(has(describe(*m), "right_collar <- (synthesised)"));
  EXPECT_TRUE(has(describe(*m), "torso <- Hips\n"));
}

struct BadMap {
  std::string text, field, what;
  ErrorKind kind = ErrorKind::kInvalid;
};

TEST(JointMapFile, ErrorsNameTheFileAndTheKey) {
  const std::string full = kFullMap;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = full;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const BadMap cases[] = {
      {with("\"left_elbow\"", "\"lefte_lbow\""), "lefte_lbow", "not a joint (expected one of torso, neck"},
      {with("\"left_elbow\": \"LeftForeArm\",", ""), "left_elbow", "missing (only the collars may be left out)"},
      {with("\"LeftForeArm\"", "true"), "left_elbow", "expected a joint name (a string) or an index, found true"},
      {with("\"LeftForeArm\"", "-3"), "left_elbow", "expected an index"},
      {with("\"LeftForeArm\"", "null"), "left_elbow", "found null"},
      {with("\"LeftForeArm\"", "\"\""), "left_elbow", "an empty joint name"},
      {"[1, 2]", "", "expected a JSON object"},
      {"{\"torso\": ", "", "not JSON", ErrorKind::kParse},
  };
  for (const BadMap& c : cases) {
    auto m = parse_joint_map(c.text, "rigs/map.json");
    ASSERT_FALSE(m) << c.text;
    EXPECT_EQ(m.error().kind(), c.kind) << m.error().message();
    EXPECT_EQ(m.error().source(), "rigs/map.json");
    EXPECT_EQ(m.error().field(), c.field) << m.error().message();
    EXPECT_TRUE(has(m.error().what(), c.what)) << m.error().message();
  }
  // Collars may be left out.
  auto no_collars = parse_joint_map(with(",\n  \"left_collar\": \"LeftShoulder\", \"right_collar\": null", ""), "m.json");
  ASSERT_TRUE(no_collars) << no_collars.error().message();
  EXPECT_FALSE((*no_collars)[SkeletonJoint::kLeftCollar]);
  // Too large.
  auto big = parse_joint_map(std::string(kMaxJointMapBytes + 1, ' '), "big.json");
  ASSERT_FALSE(big);
  EXPECT_EQ(big.error().kind(), ErrorKind::kTooLarge);
  // A missing file names the path.
  auto missing = read_joint_map("/nonexistent/map.json");
  ASSERT_FALSE(missing);
  EXPECT_TRUE(has(missing.error().message(), "/nonexistent/map.json"));
}

}  // namespace
}  // namespace avateer::avatar
