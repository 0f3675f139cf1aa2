// The CPU reference skinning (skinning.h): its formula on hand-made parts, then properties on every
// part of every shared avatar: weights sum to one, identity matrices give the file's vertices, the
// bind pose gives the skinned bind vertices (against an independent double-precision evaluation
// of the file), and a rigid transform of all joints moves every vertex rigidly.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/avatar_runtime/skinning.h"
#include "avateer/gltf_io/geometry.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

Eigen::Matrix4f rigid(const Eigen::Quaternionf& q, const Eigen::Vector3f& t) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = q.toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

// Two vertices: one on joint 1 alone, one split 0.25 / 0.75 between joints 0 and 2; one morph.
SkinnedPart two_vertices() {
  SkinnedPart p;
  p.skin = 0;
  p.positions.resize(2, 3);
  p.positions << 1, 0, 0, 0, 1, 0;
  p.normals.resize(2, 3);
  p.normals << 0, 0, 1, 1, 0, 0;
  p.joints.resize(2, 4);
  p.joints << 1, 0, 0, 0, 0, 2, 0, 0;
  p.weights.resize(2, 4);
  p.weights << 1, 0, 0, 0, 0.25f, 0.75f, 0, 0;
  p.indices = {0, 1, 1};
  p.target_names = {"up"};
  p.target_deltas = {gltf::Vectors3(2, 3)};
  p.target_deltas[0] << 0, 0.5f, 0, 0, 0, 2;
  p.target_normal_deltas = {gltf::Vectors3::Zero(2, 3)};
  return p;
}

TEST(Skinning, FormulaMorphsFirstThenTheWeightedSum) {
  const SkinnedPart p = two_vertices();
  const Eigen::Quaternionf qz(Eigen::AngleAxisf(1.5707963f, Eigen::Vector3f::UnitZ()));
  const std::vector<Eigen::Matrix4f> m = {rigid(Eigen::Quaternionf::Identity(), {1, 0, 0}), rigid(qz, {0, 0, 3}),
                                          rigid(Eigen::Quaternionf::Identity(), {0, -1, 0})};
  const gltf::Vectors3 v = skin_positions(p, m);
  EXPECT_TRUE(v.row(0).isApprox(Eigen::RowVector3f(0, 1, 3), 1e-6f)) << v;  // Rz(90) (1,0,0) + (0,0,3)
  EXPECT_TRUE(v.row(1).isApprox(0.25f * Eigen::RowVector3f(1, 1, 0) + 0.75f * Eigen::RowVector3f(0, 0, 0), 1e-6f)) << v;
  const std::vector<float> half = {0.5f};
  const gltf::Vectors3 morphed = skin_positions(p, m, half);
  EXPECT_TRUE(morphed.row(0).isApprox(Eigen::RowVector3f(-0.25f, 1, 3), 1e-6f)) << morphed;     // Rz(90) (1, 0.25, 0)
  EXPECT_TRUE(morphed.row(1).isApprox(Eigen::RowVector3f(0.25f, 0.25f, 1), 1e-6f)) << morphed;  // (0,1,1) blended
  const gltf::Vectors3 n = skin_normals(p, m);
  EXPECT_TRUE(n.row(0).isApprox(Eigen::RowVector3f(0, 0, 1), 1e-6f));
  EXPECT_TRUE(n.row(1).isApprox(Eigen::RowVector3f(1, 0, 0), 1e-6f));
  // Identity matrices give the vertices back.
  const std::vector<Eigen::Matrix4f> id(3, Eigen::Matrix4f::Identity());
  EXPECT_EQ(skin_positions(p, id), p.positions);
  // The allocation-free form writes the same numbers.
  std::vector<float> out(6, -1.0f);
  skin_positions(p, m, half, out);
  EXPECT_EQ(Eigen::Map<const gltf::Vectors3>(out.data(), 2, 3), morphed);
  skin_normals(p, m, {}, out);
  EXPECT_EQ(Eigen::Map<const gltf::Vectors3>(out.data(), 2, 3), n);
}

TEST(SkinningDeathTest, PreconditionsAbortWithTheValues) {
  const SkinnedPart p = two_vertices();
  const std::vector<Eigen::Matrix4f> two(2, Eigen::Matrix4f::Identity());
  EXPECT_DEATH(skin_positions(p, two), "joint index beyond the joint matrices \\(2 vs 2\\)");
  const std::vector<Eigen::Matrix4f> three(3, Eigen::Matrix4f::Identity());
  const std::vector<float> weights = {1, 2};
  EXPECT_DEATH(skin_positions(p, three, weights), "morph weight count");
  std::vector<float> small(5);
  EXPECT_DEATH(skin_positions(p, three, {}, small), "output size is not 3N \\(5 vs 6\\)");
}

// ---- the shared avatars -----------------------------------------------------------------------

std::vector<std::filesystem::path> shared_avatars() {
  std::vector<std::filesystem::path> out;
  const auto folder = testing::shared_data("avatars");
  if (folder.empty()) return out;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".glb" || ext == ".gltf" || ext == ".vrm") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The avatar with the repo's bone map when there is one for it.
Avatar load(const std::filesystem::path& file) {
  AvatarOptions o;
  const auto map = testing::source_root() / "bone-maps" / (file.stem().string() + ".json");
  if (std::filesystem::exists(map)) o.bone_map = map;
  auto a = load_avatar(file, o);
  EXPECT_TRUE(a) << a.error().message();
  return a ? std::move(a).value() : Avatar{};
}

// World matrices in double, from the nodes' TRS (an evaluation independent of gltf-io's and ours).
std::vector<Eigen::Matrix4d> world_double(const gltf::Document& d) {
  std::vector<Eigen::Matrix4d> w(d.nodes.size());
  std::vector<bool> done(d.nodes.size(), false);
  std::function<void(std::size_t)> visit = [&](std::size_t i) {
    if (done[i]) return;
    const gltf::Node& n = d.nodes[i];
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    if (n.matrix) {
      local = n.matrix->cast<double>();
    } else {
      Eigen::Matrix4d t = Eigen::Matrix4d::Identity(), r = Eigen::Matrix4d::Identity(), s = Eigen::Matrix4d::Identity();
      t.topRightCorner<3, 1>() = n.translation.cast<double>();
      r.topLeftCorner<3, 3>() = n.rotation.cast<double>().normalized().toRotationMatrix();
      s.diagonal().head<3>() = n.scale.cast<double>();
      local = t * r * s;
    }
    if (n.parent) {
      visit(*n.parent);
      w[i] = w[*n.parent] * local;
    } else {
      w[i] = local;
    }
    done[i] = true;
  };
  for (std::size_t i = 0; i < d.nodes.size(); ++i) visit(i);
  return w;
}

TEST(SkinningAvatars, EveryPartOfEverySharedAvatar) {
  const auto files = shared_avatars();
  if (files.empty()) GTEST_SKIP() << "shared data missing: " << (testing::shared_data_root() / "avatars").string();
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const Avatar a = load(file);
    ASSERT_FALSE(a.parts.empty());
    const double size = a.bind_bounds.diagonal().norm();
    const AvatarPose bind = bind_pose(a);
    const auto wd = world_double(a.document);
    // A rigid transform G of the whole avatar: every joint matrix (and rigid part) becomes G * M.
    const Eigen::Matrix4f g = rigid(Eigen::Quaternionf(Eigen::AngleAxisf(2.0f, Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized())),
                                    Eigen::Vector3f(u(rng), u(rng), u(rng)));
    AvatarPose moved = bind;
    for (auto& m : moved.world) m = g * m;
    for (auto& s : moved.joint_matrices) {
      for (auto& m : s) m = g * m;
    }
    long vertices = 0, skinned = 0;
    double weight_error = 0, identity_error = 0, file_error = 0, reference_error = 0, rigid_error = 0, normal_error = 0;
    float ibm_mismatch = 0;
    for (const auto& s : a.bind_joint_matrices) {
      for (const auto& m : s) ibm_mismatch = std::max(ibm_mismatch, (m - Eigen::Matrix4f::Identity()).cwiseAbs().maxCoeff());
    }
    for (const SkinnedPart& part : a.parts) {
      const Eigen::Index n = part.positions.rows();
      vertices += n;
      const auto matrices = part_joint_matrices(bind, part);
      // Weights: non-negative, summing to one.
      ASSERT_GE(part.weights.minCoeff(), 0.0f);
      weight_error = std::max(weight_error, static_cast<double>((part.weights.rowwise().sum().array() - 1.0f).abs().maxCoeff()));
      // Identity matrices give the file's vertices.
      const std::vector<Eigen::Matrix4f> id(matrices.size(), Eigen::Matrix4f::Identity());
      identity_error = std::max(identity_error, static_cast<double>((skin_positions(part, id) - part.positions).cwiseAbs().maxCoeff()));
      // The bind pose against the file, in double: sum_k w_k (world_d[joint] * ibm) v, or world_d[node] v.
      const gltf::Vectors3 v = skin_positions(part, matrices);
      for (Eigen::Index r = 0; r < n; ++r) {
        Eigen::Vector4d want = Eigen::Vector4d::Zero();
        const Eigen::Vector4d p = part.positions.row(r).transpose().cast<double>().homogeneous();
        for (int k = 0; k < 4; ++k) {
          const double w = part.weights(r, k);
          if (w == 0.0) continue;
          if (part.skin) {
            const gltf::Skin& s = a.document.skins[*part.skin];
            want += w * (wd[s.joints[part.joints(r, k)]] * s.inverse_bind_matrices[part.joints(r, k)].cast<double>() * p);
          } else {
            want += w * (wd[part.node] * p);
          }
        }
        reference_error = std::max(reference_error, (v.row(r).transpose().cast<double>() - want.head<3>()).norm());
      }
      if (part.skin) {
        skinned += n;
        file_error = std::max(file_error, static_cast<double>((v - part.positions).rowwise().norm().maxCoeff()));
      }
      // A rigid transform of every joint moves every vertex (and normal) rigidly.
      const gltf::Vectors3 vm = skin_positions(part, part_joint_matrices(moved, part));
      const gltf::Vectors3 want = ((g.topLeftCorner<3, 3>() * v.transpose()).colwise() + g.topRightCorner<3, 1>()).transpose();
      rigid_error = std::max(rigid_error, static_cast<double>((vm - want).rowwise().norm().maxCoeff()));
      const gltf::Vectors3 nb = skin_normals(part, matrices);
      const gltf::Vectors3 nm = skin_normals(part, part_joint_matrices(moved, part));
      const gltf::Vectors3 nwant = (g.topLeftCorner<3, 3>() * nb.transpose()).transpose();
      normal_error = std::max(normal_error, static_cast<double>((nm - nwant).rowwise().norm().maxCoeff()));
    }
    EXPECT_LT(weight_error, 1e-6);
    EXPECT_LT(identity_error, 1e-6 * size);
    EXPECT_LT(reference_error, 1e-5 * size);
    EXPECT_LT(rigid_error, 1e-5 * size);
    EXPECT_LT(normal_error, 1e-4);
    std::printf(
        "[ skinning ] %s: %ld vertices (%ld skinned); bind pose |skinned - file POSITION| = %.3g m (max |world * "
        "inverseBind - I| = %.3g); vs double reference %.2g m; rigid motion %.2g m, normals %.2g; weight sums "
        "within %.2g\n",
        file.filename().c_str(), vertices, skinned, file_error, ibm_mismatch, reference_error, rigid_error, normal_error, weight_error);
  }
}

// Where a file's inverse bind matrices match its nodes (Kenney), the bind pose gives the file's
// vertices; where every joint matrix is one common transform C (CesiumMan: its Z_UP root), the
// bind vertices are C times the file's.
TEST(SkinningAvatars, BindPoseVerticesOfConsistentFiles) {
  const auto files = shared_avatars();
  if (files.empty()) GTEST_SKIP() << "shared data missing: avatars";
  int checked = 0;
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const Avatar a = load(file);
    const AvatarPose bind = bind_pose(a);
    for (const SkinnedPart& part : a.parts) {
      if (!part.skin) continue;
      const auto& m = a.bind_joint_matrices[*part.skin];
      bool common = true;
      for (const auto& x : m) common = common && (x - m[0]).cwiseAbs().maxCoeff() < 1e-5f * std::max(1.0f, m[0].cwiseAbs().maxCoeff());
      if (!common) continue;
      ++checked;
      const gltf::Vectors3 v = skin_positions(part, part_joint_matrices(bind, part));
      const gltf::Vectors3 want = ((m[0].topLeftCorner<3, 3>() * part.positions.transpose()).colwise() + m[0].topRightCorner<3, 1>()).transpose();
      EXPECT_LT((v - want).rowwise().norm().maxCoeff(), 1e-5f * a.bind_bounds.diagonal().norm());
      if (m[0].isIdentity(1e-5f)) {
        EXPECT_LT((v - part.positions).rowwise().norm().maxCoeff(), 1e-5f);
      }
    }
  }
  EXPECT_GE(checked, 3);  // CesiumMan's one part, Kenney's two
}

}  // namespace
}  // namespace avateer::avatar
