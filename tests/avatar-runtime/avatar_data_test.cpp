// The shared avatars (../shared/data/avatars) with the repo's bone maps (bone-maps/): what maps
// and what does not, the bind pose, the retarget rig, and the test that Algorithm 1's directions
// reach the avatar: under random global rotations every mapped bone, and the mesh it drives,
// points along global[j] * (its bind direction).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/avatar_runtime/skinning.h"
#include "avateer/gltf_io/geometry.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

struct Case {
  const char* file;
  const char* bone_map;
  std::set<std::string> unmapped;
};

const std::vector<Case> kCases = {
    {"avatars/CesiumMan.glb", "bone-maps/CesiumMan.json", {"left_collar", "right_collar"}},
    {"avatars/RobotExpressive.glb", "bone-maps/RobotExpressive.json", {"left_collar", "right_collar", "left_wrist", "right_wrist"}},
    {"avatars/character-female-a.glb",
     "bone-maps/character-female-a.json",
     {"neck", "left_collar", "right_collar", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_knee", "right_knee", "left_foot",
      "right_foot"}},
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

Eigen::Vector3f origin(const Eigen::Matrix4f& m) { return m.topRightCorner<3, 1>(); }

std::optional<Avatar> load_case(const Case& c) {
  const auto path = testing::shared_data(c.file);
  if (path.empty()) return std::nullopt;
  auto a = load_avatar(path, {.bone_map = testing::source_root() / c.bone_map});
  EXPECT_TRUE(a) << a.error().message();
  if (!a) return std::nullopt;
  return std::move(a).value();
}

#define LOAD_OR_SKIP(var, c)                                                                       \
  if (testing::shared_data((c).file).empty()) GTEST_SKIP() << "shared data missing: " << (c).file; \
  const std::optional<Avatar> var##_loaded = load_case(c);                                         \
  ASSERT_TRUE(var##_loaded);                                                                       \
  const Avatar& var = *var##_loaded

RetargetedPose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  RetargetedPose p;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kJointCount); ++j) {
    p.global[j] = Eigen::Quaternionf(Eigen::AngleAxisf(3.0f * u(rng), Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized()));
    p.local[j].setIdentity();
  }
  p.root_translation = Eigen::Vector3f(u(rng), u(rng), u(rng)) * 0.5f;
  return p;
}

// The joint whose rotation turns node n: the nearest mapped node at or above n along `follows`.
int owner(const Avatar& a, std::size_t n) {
  std::optional<std::size_t> m = n;
  for (std::size_t steps = 0; m && steps <= a.follows.size(); ++steps, m = a.follows[*m]) {
    if (a.node_joint[*m] >= 0) return a.node_joint[*m];
  }
  return -1;
}

class SharedAvatar : public ::testing::TestWithParam<Case> {};

TEST_P(SharedAvatar, LoadsWithItsBoneMap) {
  LOAD_OR_SKIP(a, GetParam());
  EXPECT_EQ(a.rule, BoneMapRule::kFile);
  EXPECT_EQ(std::set<std::string>(a.unmapped.begin(), a.unmapped.end()), GetParam().unmapped);
  ASSERT_TRUE(a.head_node);
  long vertices = 0, skinned = 0, triangles = 0, zero = 0;
  for (const SkinnedPart& p : a.parts) {
    vertices += p.positions.rows();
    skinned += p.skin ? p.positions.rows() : 0;
    triangles += static_cast<long>(p.indices.size() / 3);
    zero += p.zero_weight_vertices;
  }
  EXPECT_GT(skinned, 0);
  std::string unmapped;
  for (const auto& u : a.unmapped) unmapped += " " + u;
  const Eigen::Vector3f lo = a.bind_bounds.min(), hi = a.bind_bounds.max();
  std::printf(
      "[ avatar ] %s: %zu parts, %ld vertices (%ld skinned), %ld triangles, %ld zero-weight rows; bounds "
      "[%.3f %.3f %.3f]..[%.3f %.3f %.3f]; chin at [%.3f %.3f %.3f]; unmapped:%s\n",
      GetParam().file, a.parts.size(), vertices, skinned, triangles, zero, lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), a.chin_anchor_bind(0, 3),
      a.chin_anchor_bind(1, 3), a.chin_anchor_bind(2, 3), unmapped.c_str());
  // Up is +Y: the head bone is above the lower 40% of the bounds (Kenney's head is half its
  // height) and above the hips.
  EXPECT_GT(origin(a.bind_world[*a.head_node]).y(), lo.y() + 0.4f * (hi.y() - lo.y()));
  EXPECT_LT(origin(a.bind_world[*a.joint_nodes[static_cast<std::size_t>(Joint::kLeftHip)]]).y(), origin(a.bind_world[*a.head_node]).y());
  // The chin anchor sits in front of the head bone, inside (or at) the avatar's bounds.
  EXPECT_GT(a.chin_anchor_bind(2, 3), origin(a.bind_world[*a.head_node]).z());
  EXPECT_TRUE(a.bind_bounds.exteriorDistance(Eigen::Vector3f(origin(a.chin_anchor_bind))) < 0.05f * a.bind_bounds.diagonal().norm());
}

TEST_P(SharedAvatar, FacesPlusZWithItsLeftAtPlusX) {
  LOAD_OR_SKIP(a, GetParam());
  const RetargetRig rig = retarget_rig(a);
  auto at = [&](Joint j) { return *rig.bind_positions[static_cast<std::size_t>(j)]; };
  const Eigen::Vector3f left = (at(Joint::kLeftHip) - at(Joint::kRightHip)) + (at(Joint::kLeftShoulder) - at(Joint::kRightShoulder));
  EXPECT_GT(left.normalized().x(), 0.95f);
  EXPECT_GT(left.normalized().cross(Eigen::Vector3f::UnitY()).z(), 0.9f);  // forward = left x up = +Z
}

TEST_P(SharedAvatar, BindPoseIsTheFilesDefaultPose) {
  LOAD_OR_SKIP(a, GetParam());
  const AvatarPose p = bind_pose(a);
  EXPECT_EQ(p.world, a.bind_world);  // exactly
  EXPECT_EQ(p.world, gltf::world_matrices(a.document).value());
  for (std::size_t s = 0; s < a.document.skins.size(); ++s) {
    const auto file = gltf::joint_matrices(a.document, a.bind_world, s).value();
    ASSERT_EQ(p.joint_matrices[s].size(), file.size());
    for (std::size_t k = 0; k < file.size(); ++k) EXPECT_EQ(p.joint_matrices[s][k], file[k]) << "skin " << s << " joint " << k;
  }
  EXPECT_EQ(p.chin_anchor, a.chin_anchor_bind);
}

TEST_P(SharedAvatar, RetargetRigHasEveryMappedJointAndTheTips) {
  LOAD_OR_SKIP(a, GetParam());
  const RetargetRig rig = retarget_rig(a);
  std::string tips;
  for (int j = 0; j < kJointCount; ++j) {
    const auto k = static_cast<std::size_t>(j);
    EXPECT_EQ(rig.bind_positions[k].has_value(), a.joint_nodes[k].has_value()) << schema::joint_name(static_cast<Joint>(j));
    if (rig.bind_tips[k]) {
      tips += std::string(" ") + schema::joint_name(static_cast<Joint>(j));
      EXPECT_TRUE(a.bind_bounds.contains(*rig.bind_tips[k])) << schema::joint_name(static_cast<Joint>(j));
    }
  }
  // The head, the wrists and feet present, and every mapped joint with nothing mapped below it,
  // has a tip.
  for (Joint j : {Joint::kHead, Joint::kLeftWrist, Joint::kRightWrist, Joint::kLeftFoot, Joint::kRightFoot}) {
    if (!a.joint_nodes[static_cast<std::size_t>(j)]) continue;
    EXPECT_TRUE(rig.bind_tips[static_cast<std::size_t>(j)]) << schema::joint_name(j);
  }
  // The head's tip is above the head bone.
  EXPECT_GT(rig.bind_tips[static_cast<std::size_t>(Joint::kHead)]->y(), rig.bind_positions[static_cast<std::size_t>(Joint::kHead)]->y());
  auto model = prepare_retarget(rig);
  std::printf("[ avatar ] %s: tips:%s; prepare_retarget: %s\n", GetParam().file, tips.c_str(), model ? "ok" : model.error().message().c_str());
  if (a.joint_nodes[static_cast<std::size_t>(Joint::kNeck)]) {
    EXPECT_TRUE(model) << model.error().message();
  }
}

// Algorithm 1's output reaching the avatar: for every bone whose end is a mapped joint's node
// turned by the bone's own joint (only unmapped nodes, or a re-hung limb, in between), the posed
// direction is global[j] times the bind direction; the same for each tip; and every vertex that
// only nodes turned by joint j skin moves rigidly with it.
TEST_P(SharedAvatar, RandomGlobalRotationsTurnEveryMappedBone) {
  LOAD_OR_SKIP(a, GetParam());
  const RetargetRig rig = retarget_rig(a);
  std::mt19937 rng(11);
  int bones = 0, tips = 0, skipped = 0;
  double worst = 0, worst_mesh = 0;
  std::set<std::string> other;
  for (int trial = 0; trial < 10; ++trial) {
    const RetargetedPose rp = random_pose(rng);
    const AvatarPose p = pose_avatar(a, rp);
    auto expect_direction = [&](int j, const Eigen::Vector3f& bind_dir, const Eigen::Vector3f& posed_dir, const char* what) {
      const Eigen::Vector3f want = rp.global[static_cast<std::size_t>(j)].toRotationMatrix() * bind_dir.normalized();
      const double err = (posed_dir.normalized() - want).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-4) << what << " of " << schema::joint_name(static_cast<Joint>(j));
    };
    for (int c = 0; c < kJointCount; ++c) {
      const auto cn = a.joint_nodes[static_cast<std::size_t>(c)];
      auto pj = schema::joint_parent(static_cast<Joint>(c));
      while (pj && !a.joint_nodes[static_cast<std::size_t>(*pj)]) pj = schema::joint_parent(*pj);
      if (!cn || !pj) continue;
      const int j = static_cast<int>(*pj);
      const std::size_t jn = *a.joint_nodes[static_cast<std::size_t>(j)];
      if (!a.follows[*cn] || owner(a, *a.follows[*cn]) != j) {
        // The node hangs elsewhere (e.g. shoulders below the spine, not the neck): its direction
        // from this joint follows another joint's rotation.
        if (trial == 0) other.insert(std::string(schema::joint_name(*pj)) + "->" + schema::joint_name(static_cast<Joint>(c)));
        ++skipped;
        continue;
      }
      expect_direction(j, origin(a.bind_world[*cn]) - origin(a.bind_world[jn]), origin(p.world[*cn]) - origin(p.world[jn]), "bone");
      ++bones;
    }
    for (int j = 0; j < kJointCount; ++j) {
      const auto& tip = rig.bind_tips[static_cast<std::size_t>(j)];
      if (!tip) continue;
      const std::size_t jn = *a.joint_nodes[static_cast<std::size_t>(j)];
      const Eigen::Vector4f posed_tip = p.motion[jn] * tip->homogeneous();
      expect_direction(j, *tip - origin(a.bind_world[jn]), posed_tip.head<3>() - origin(p.world[jn]), "tip");
      ++tips;
    }
    // The mesh: vertices skinned only by nodes that joint j turns move rigidly with joint j.
    const AvatarPose bind = bind_pose(a);
    for (const SkinnedPart& part : a.parts) {
      const gltf::Vectors3 vb = skin_positions(part, part_joint_matrices(bind, part));
      const gltf::Vectors3 vp = skin_positions(part, part_joint_matrices(p, part));
      for (Eigen::Index v = 0; v < vb.rows(); ++v) {
        int j = -2;
        for (int k = 0; k < 4 && j != -1; ++k) {
          if (part.weights(v, k) == 0.0f) continue;
          const std::size_t node = part.skin ? a.document.skins[*part.skin].joints[part.joints(v, k)] : part.node;
          const int o = owner(a, node);
          j = (j == -2 || j == o) ? o : -1;
        }
        if (j < 0) continue;
        const std::size_t jn = *a.joint_nodes[static_cast<std::size_t>(j)];
        const Eigen::Vector3f want = (p.motion[jn] * Eigen::Vector3f(vb.row(v).transpose()).homogeneous()).head<3>();
        worst_mesh = std::max(worst_mesh, static_cast<double>((Eigen::Vector3f(vp.row(v).transpose()) - want).norm()));
      }
    }
  }
  const double size = a.bind_bounds.diagonal().norm();
  EXPECT_LT(worst_mesh, 1e-5 * size);
  EXPECT_GT(bones, 0);
  std::string others;
  for (const auto& o : other) others += " " + o;
  std::printf(
      "[ avatar ] %s: %d bone and %d tip directions over 10 random poses, worst |unit error| %.2g; vertices "
      "rigid with their joint within %.2g m (size %.2f); not node bones:%s\n",
      GetParam().file, bones, tips, worst, worst_mesh, size, others.c_str());
}

TEST_P(SharedAvatar, NameRulesAloneStillLoad) {
  if (testing::shared_data(GetParam().file).empty()) GTEST_SKIP() << "shared data missing: " << GetParam().file;
  auto a = load_avatar(testing::shared_data(GetParam().file));
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(a->rule, BoneMapRule::kNames);
  std::string unmapped;
  for (const auto& u : a->unmapped) unmapped += " " + u;
  std::printf("[ avatar ] %s without a bone map: unmapped:%s\n", GetParam().file, unmapped.c_str());
  // A pose still works.
  std::mt19937 rng(2);
  const AvatarPose p = pose_avatar(*a, random_pose(rng));
  for (const auto& m : p.world) EXPECT_TRUE(m.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Avatars, SharedAvatar, ::testing::ValuesIn(kCases), [](const ::testing::TestParamInfo<Case>& info) {
  std::string n = std::filesystem::path(info.param.file).stem().string();
  for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return n;
});

TEST(SharedAvatars, RobotExpressiveColoursAndExpressions) {
  LOAD_OR_SKIP(a, kCases[1]);
  std::set<std::array<float, 4>> colours;
  int with_targets = 0;
  for (const SkinnedPart& p : a.parts) {
    colours.insert({p.base_color[0], p.base_color[1], p.base_color[2], p.base_color[3]});
    if (p.target_names.empty()) continue;
    ++with_targets;
    EXPECT_EQ(p.target_names, (std::vector<std::string>{"Angry", "Surprised", "Sad"}));
    EXPECT_FALSE(p.skin);  // the face meshes are rigid, under the head
    const std::vector<float> w = expression_weights(a, p, std::vector<schema::NamedWeight>{{"AU26", 0.4f}, {"AU4", 0.2f}});
    ASSERT_EQ(w.size(), 3u);
    EXPECT_NEAR(w[0], 0.3f, 1e-6f);  // Angry = 1.5 * AU4
    EXPECT_NEAR(w[1], 0.6f, 1e-6f);  // Surprised = 1.5 * AU26 (+ 0.5 * AU1, absent)
    EXPECT_EQ(w[2], 0.0f);
  }
  EXPECT_EQ(with_targets, 3);
  EXPECT_EQ(colours.size(), 3u);  // Grey, Main, Black
  // The feet (IK bones under the root Bone) follow the knees.
  const std::size_t foot = *a.joint_nodes[static_cast<std::size_t>(Joint::kLeftFoot)];
  EXPECT_EQ(a.follows[foot], a.joint_nodes[static_cast<std::size_t>(Joint::kLeftKnee)]);
  EXPECT_EQ(a.document.nodes[*a.root_node].name, "Bone");
}

}  // namespace
}  // namespace avateer::avatar
