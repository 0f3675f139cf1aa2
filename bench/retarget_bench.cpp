// bench_retarget: Algorithm 1 (avatar_runtime/retarget.h), the time per skeleton of
// Retargeter::retarget on the synthetic T-pose rig, with each option beyond the paper and with
// all of them (the target: at most 1 microsecond per skeleton). One iteration = one skeleton.
//
// The peer: the bare paper per bone with Eigen's Quaternion::FromTwoVectors for q_lo and q_i =
// q_pa^-1 q_lo, no validation, holds, torso frame or re-chaining: what any implementation costs at
// least. The ratio ours / peer is the cost of the checks, the root and the positions.
//   bench_retarget --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "avateer/avatar_runtime/retarget.h"
#include "retarget_fixtures.h"

namespace {

using namespace avateer;
using namespace avateer::avatar;
using namespace avateer::avatar::retarget_fixtures;

// 256 frames (8.5 s at 30 Hz) of a smooth motion, as a sensor gives: every bone swinging about
// its own axis (up to 50 degrees, 0.2-1.5 Hz) in its parent's frame, the body turning; each joint
// with a sensor orientation (its FK rotation times a fixed offset: the sensor's own axes, for the
// twist). Camera space.
const std::vector<schema::SkeletonFrame>& frames() {
  static const std::vector<schema::SkeletonFrame> f = [] {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::array<Eigen::Vector3f, kJointCount> axis;
    std::array<float, kJointCount> amplitude, hertz, phase;
    std::array<Eigen::Quaternionf, kJointCount> offset;
    for (int j = 0; j < kJointCount; ++j) {
      axis[j] = Eigen::Vector3f(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f).normalized();
      amplitude[j] = 0.87f * u(rng);
      hertz[j] = 0.2f + 1.3f * u(rng);
      phase[j] = 6.28f * u(rng);
      offset[j] = Eigen::Quaternionf::UnitRandom();
    }
    const Positions b = tpose_positions();
    std::vector<schema::SkeletonFrame> v;
    for (int k = 0; k < 256; ++k) {
      const float t = static_cast<float>(k) / 30.0f;
      std::array<Eigen::Quaternionf, kJointCount> g;
      Positions p;
      g[0] = Eigen::Quaternionf(Eigen::AngleAxisf(amplitude[0] * std::sin(6.28f * hertz[0] * t + phase[0]), Eigen::Vector3f::UnitY()));
      p[0] = b[0] + Eigen::Vector3f(0.3f * std::sin(t), 0.0f, 0.2f * t);
      for (int j = 1; j < kJointCount; ++j) {
        const int pa = parent(j);
        g[j] = g[pa] * Eigen::Quaternionf(Eigen::AngleAxisf(amplitude[j] * std::sin(6.28f * hertz[j] * t + phase[j]), axis[j]));
        p[j] = p[pa] + g[pa] * (b[j] - b[pa]);
      }
      schema::SkeletonFrame frame = frame_from_avatar(p);
      for (int j = 0; j < kJointCount; ++j) frame.joints[j].orientation = flip(Eigen::Matrix3f((g[j] * offset[j]).toRotationMatrix()));
      v.push_back(frame);
    }
    return v;
  }();
  return f;
}

void run(benchmark::State& state, const RetargetOptions& options) {
  Retargeter r(prepare_retarget(tpose_rig()).value(), options);
  const auto& f = frames();
  std::size_t k = 0;
  double t = 0;
  for (auto _ : state) {
    RetargetedPose p = r.retarget(f[k], t);
    benchmark::DoNotOptimize(p);
    k = (k + 1) % f.size();
    t += 1.0 / 30;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Retarget(benchmark::State& state) { run(state, {}); }
void BM_RetargetTwist(benchmark::State& state) { run(state, {.twist = true}); }
void BM_RetargetCones(benchmark::State& state) { run(state, {.cones = true}); }
void BM_RetargetFilter(benchmark::State& state) { run(state, {.filter = true}); }
void BM_RetargetAllOptions(benchmark::State& state) { run(state, {.twist = true, .cones = true, .filter = true}); }
BENCHMARK(BM_Retarget);
BENCHMARK(BM_RetargetTwist);
BENCHMARK(BM_RetargetCones);
BENCHMARK(BM_RetargetFilter);
BENCHMARK(BM_RetargetAllOptions);

// The peer (see the top): q_lo = FromTwoVectors(d_i, s_i), q_i = q_pa^-1 q_lo, per bone.
void BM_PeerBarePaper(benchmark::State& state) {
  const RetargetModel m = prepare_retarget(tpose_rig()).value();
  const auto& f = frames();
  std::size_t k = 0;
  std::array<Eigen::Quaternionf, kJointCount> global, local;
  for (auto _ : state) {
    const schema::SkeletonFrame& frame = f[k];
    global[0] = local[0] = Eigen::Quaternionf::Identity();
    for (int i = 1; i < kJointCount; ++i) {
      const int pa = parent(i), c = m.tracked_child[i];
      if (c < 0) {
        global[i] = global[pa];
        local[i] = Eigen::Quaternionf::Identity();
        continue;
      }
      const Eigen::Vector3f s = flip(frame.joints[c].position) - flip(frame.joints[i].position);
      global[i] = Eigen::Quaternionf::FromTwoVectors(m.rest_direction[i], s);
      local[i] = global[pa].conjugate() * global[i];
    }
    benchmark::DoNotOptimize(global);
    benchmark::DoNotOptimize(local);
    k = (k + 1) % f.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PeerBarePaper);

}  // namespace

BENCHMARK_MAIN();
