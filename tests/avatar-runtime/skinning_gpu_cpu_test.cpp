// GPU skinning (render's GLSL, read back by transform feedback on Mesa llvmpipe) against the CPU
// reference (skinning.h), on every avatar in ../shared/data/avatars, at the bind pose and at
// posed frames: the two must give the same vertices to within 1e-4 (metres, model space).
// Also: every part's weights sum to one (L1) after loading.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/avatar_runtime/skinning.h"
#include "avateer/render/device.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

std::vector<std::filesystem::path> shared_avatars(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".glb" || ext == ".gltf" || ext == ".vrm") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A pose with every mapped joint turned by a random rotation of up to ~60 degrees.
RetargetedPose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  RetargetedPose p;
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3f axis = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    p.global[j] = Eigen::Quaternionf(Eigen::AngleAxisf(u(rng) * 1.05f, axis));
    p.local[j] = Eigen::Quaternionf::Identity();
    p.positions[j].setZero();
  }
  p.root_translation = Eigen::Vector3f(u(rng), 0.1f * u(rng), u(rng)) * 0.3f;
  return p;
}

render::MeshData gpu_mesh(const SkinnedPart& part) {
  render::MeshData m;
  m.positions = part.positions;
  m.normals = part.normals;
  m.joints = part.joints;
  m.weights = part.weights;
  m.indices = part.indices;
  return m;
}

TEST(SkinningGpuCpu, AgreeOnEveryAvatarToWithin1e4) {
  AVATEER_REQUIRE_DATA(folder, "avatars");
  auto made = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = 64, .height = 64});
  if (!made) GTEST_SKIP() << "no EGL surfaceless context here: " << made.error().message();
  render::Device& device = made.value();

  const auto files = shared_avatars(folder);
  ASSERT_GE(files.size(), 3u) << folder;
  std::mt19937 rng(7);
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    AvatarOptions options;
    const auto map = avateer::testing::source_root() / "bone-maps" / (file.stem().string() + ".json");
    if (std::filesystem::exists(map)) options.bone_map = map;
    Result<Avatar> loaded = load_avatar(file, options);
    ASSERT_TRUE(loaded) << loaded.error().message();
    const Avatar& avatar = loaded.value();
    std::vector<AvatarPose> poses{bind_pose(avatar)};
    for (int k = 0; k < 3; ++k) poses.push_back(pose_avatar(avatar, random_pose(rng)));

    double worst = 0;
    long vertices = 0;
    for (const SkinnedPart& part : avatar.parts) {
      if (!part.skin) continue;
      // Weights sum to one (the L1 normalisation of the paper).
      for (Eigen::Index v = 0; v < part.weights.rows(); ++v) {
        ASSERT_NEAR(part.weights.row(v).sum(), 1.0f, 1e-6f) << "vertex " << v;
        ASSERT_GE(part.weights.row(v).minCoeff(), 0.0f) << "vertex " << v;
      }
      auto mesh = device.create_mesh(gpu_mesh(part));
      ASSERT_TRUE(mesh) << mesh.error().message();
      for (const AvatarPose& pose : poses) {
        const std::vector<Eigen::Matrix4f>& bones = pose.joint_matrices.at(*part.skin);
        const gltf::Vectors3 cpu = skin_positions(part, bones);
        auto gpu = device.skin_positions(mesh.value(), bones);
        ASSERT_TRUE(gpu) << gpu.error().message();
        ASSERT_EQ(gpu->rows(), cpu.rows());
        worst = std::max(worst, static_cast<double>((gpu.value() - cpu).cwiseAbs().maxCoeff()));
      }
      vertices += part.positions.rows();
      ASSERT_TRUE(device.destroy(mesh.value()));
    }
    EXPECT_GT(vertices, 0);
    EXPECT_LT(worst, 1e-4) << "largest |GPU - CPU| over " << vertices << " vertices x " << poses.size() << " poses";
    std::printf("[ skinning ] %s: %ld skinned vertices, %zu poses, max |GPU - CPU| = %.3g m\n", file.filename().c_str(), vertices, poses.size(),
                worst);
  }
}

}  // namespace
}  // namespace avateer::avatar
