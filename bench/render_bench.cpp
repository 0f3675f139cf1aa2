// bench_render: the renderer offscreen (EGL surfaceless; Mesa llvmpipe here, no GPU), frames per
// second with 1, 10 and 50 avatars, each walking its own phase of the CMU walk (131_01.bvh)
// retargeted by Algorithm 1 every frame. One iteration = one frame: AvatarScene::update (Algorithm
// 1 + pose_avatar per user), draw, and the readback of the 640 x 480 picture (what an offscreen
// render to PNG does, and what makes the GPU finish).
//
// The peer, side by side: the same scene skinned on the CPU (skinning.h) and uploaded every frame
// instead of skinned by the GLSL program. The ratio GPU / CPU is what GPU skinning buys on this
// machine (on llvmpipe the "GPU" is the CPU too).
//   bench_render --benchmark_counters_tabular=true
// Without ../shared/data, the avatar is the generated capsule man standing in its bind pose.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/bvh_skeleton.h"
#include "avateer/avatar_runtime/scene.h"
#include "avateer/render/device.h"
#include "shared_data.h"

namespace {

using namespace avateer;
using namespace avateer::avatar;

constexpr int kWidth = 640, kHeight = 480;

struct Inputs {
  std::shared_ptr<const Avatar> avatar;
  std::vector<schema::SkeletonFrame> walk;  // empty: bind pose
  std::string label;
};

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs i;
    AvatarLibrary library;
    const auto avatar = avateer::bench::shared_data_root() / "avatars/CesiumMan.glb";
    const auto clip = avateer::bench::shared_data_root() / "body/bvh/cmu_131/131_01.bvh";
    if (auto a = library.load(avatar); a) {
      i.avatar = a.value();
      i.label = "CesiumMan";
    } else {
      i.avatar = library.capsule_man();
      i.label = "capsule man";
    }
    if (auto c = read_bvh_skeleton(clip); c) {
      i.walk = c->frames;
      i.label += " + 131_01 walk";
    }
    return i;
  }();
  return in;
}

void run(benchmark::State& state, bool gpu) {
  const int users = static_cast<int>(state.range(0));
  auto made = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = kWidth, .height = kHeight});
  if (!made) {
    state.SkipWithError(("no EGL surfaceless context: " + made.error().message()).c_str());
    return;
  }
  render::Device& device = made.value();
  const Inputs& in = inputs();
  SceneOptions options;
  options.gpu_skinning = gpu;
  AvatarScene scene(options);
  for (int u = 0; u < users; ++u) {
    char name[16];
    std::snprintf(name, sizeof name, "user%02d", u);
    if (Status s = scene.add_user(name, in.avatar); !s) {
      state.SkipWithError(s.error().message().c_str());
      return;
    }
  }
  const std::vector<std::string> names = scene.user_names();
  std::size_t frame = 0;
  double seconds = 0;
  std::size_t parts = 0;
  for (auto _ : state) {
    if (!in.walk.empty()) {
      for (std::size_t u = 0; u < names.size(); ++u) {
        const schema::SkeletonFrame& f = in.walk[(frame + 37 * u) % in.walk.size()];
        (void)scene.set_skeleton(names[u], f, seconds);
      }
    }
    scene.update(seconds);
    if (Status s = scene.draw(device, scene.default_camera(float(kWidth) / kHeight)); !s) {
      state.SkipWithError(s.error().message().c_str());
      return;
    }
    auto pixels = device.read_pixels();
    benchmark::DoNotOptimize(pixels);
    parts = scene.last_draw().part_draws;
    ++frame;
    seconds += 1.0 / 120.0;
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["part_draws"] = static_cast<double>(parts);
  state.SetLabel(in.label + (gpu ? ", GLSL skinning" : ", CPU skinning (peer)"));
}

void BM_OffscreenGpuSkinning(benchmark::State& state) { run(state, true); }
void BM_OffscreenCpuSkinning(benchmark::State& state) { run(state, false); }

BENCHMARK(BM_OffscreenGpuSkinning)->Arg(1)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_OffscreenCpuSkinning)->Arg(1)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
