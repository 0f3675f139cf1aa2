// bench_skinning: the CPU reference skinning (avatar-runtime skinning.h) on each shared avatar,
// in vertices per second (the items_per_second counter; every part's vertices, a rigid part being
// skinned by its one matrix, as the renderer's CPU path does), for positions, normals, and
// positions with the morph targets applied. One iteration skins every part of the avatar once in
// a fixed random pose (pose_avatar of random global rotations), into preallocated buffers (the
// allocation-free form). Posing itself is timed apart (pose_avatar, nodes per second).
//   bench_skinning --benchmark_counters_tabular=true
// The peer, render's GLSL skinning, is timed by bench_render (GPU vs CPU per frame).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/avatar_runtime/skinning.h"
#include "shared_data.h"

namespace {

using namespace avateer;
using namespace avateer::avatar;

RetargetedPose random_pose() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  RetargetedPose p;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kJointCount); ++j) {
    p.global[j] = Eigen::Quaternionf(Eigen::AngleAxisf(u(rng), Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized()));
    p.local[j].setIdentity();
  }
  return p;
}

enum class What { kPositions, kNormals, kMorphedPositions };

void skin(benchmark::State& state, const Avatar* avatar, What what) {
  const AvatarPose pose = pose_avatar(*avatar, random_pose());
  std::vector<std::vector<float>> out;
  std::vector<std::vector<float>> morphs;
  long vertices = 0;
  for (const SkinnedPart& p : avatar->parts) {
    out.emplace_back(static_cast<std::size_t>(3 * p.positions.rows()));
    morphs.emplace_back(p.target_deltas.size(), 0.5f);
    vertices += p.positions.rows();
  }
  for (auto _ : state) {
    for (std::size_t k = 0; k < avatar->parts.size(); ++k) {
      const SkinnedPart& p = avatar->parts[k];
      const auto m = part_joint_matrices(pose, p);
      if (what == What::kNormals)
        skin_normals(p, m, {}, out[k]);
      else
        skin_positions(p, m, what == What::kMorphedPositions ? std::span<const float>(morphs[k]) : std::span<const float>(), out[k]);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * vertices);
  state.counters["vertices"] = static_cast<double>(vertices);
}

void pose(benchmark::State& state, const Avatar* avatar) {
  const RetargetedPose p = random_pose();
  AvatarPose out = bind_pose(*avatar);
  for (auto _ : state) {
    pose_avatar(*avatar, p, std::nullopt, out);
    benchmark::DoNotOptimize(out.world.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(avatar->bind_world.size()));
  state.counters["nodes"] = static_cast<double>(avatar->bind_world.size());
}

}  // namespace

int main(int argc, char** argv) {
  static std::vector<Avatar> avatars;  // kept alive for the registered benchmarks
  static std::vector<std::string> names;
  for (const char* file : {"CesiumMan", "RobotExpressive", "character-female-a"}) {
    const auto path = avateer::bench::shared_data_root() / "avatars" / (std::string(file) + ".glb");
    AvatarOptions o;
    const auto map = std::filesystem::path(AVATEER_SOURCE_DIR) / "bone-maps" / (std::string(file) + ".json");
    if (std::filesystem::exists(map)) o.bone_map = map;
    auto a = load_avatar(path, o);
    if (!a) {
      std::fprintf(stderr, "bench_skinning: skipping %s: %s\n", file, a.error().message().c_str());
      continue;
    }
    avatars.push_back(std::move(a).value());
    names.push_back(file);
  }
  for (std::size_t i = 0; i < avatars.size(); ++i) {
    const Avatar* a = &avatars[i];
    benchmark::RegisterBenchmark(("skin_positions/" + names[i]).c_str(), skin, a, What::kPositions);
    benchmark::RegisterBenchmark(("skin_normals/" + names[i]).c_str(), skin, a, What::kNormals);
    benchmark::RegisterBenchmark(("skin_positions_morphed/" + names[i]).c_str(), skin, a, What::kMorphedPositions);
    benchmark::RegisterBenchmark(("pose_avatar/" + names[i]).c_str(), pose, a);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
