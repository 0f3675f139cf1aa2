// AvatarScene drawn for real, offscreen (EGL surfaceless; the tests skip with a message where no
// context can be made): GPU and CPU skinning give the same picture; the CMU walk (cmu_131/131_01)
// retargeted onto CesiumMan and onto RobotExpressive renders a silhouette of plausible size that
// moves across the frames (needs ../shared/data); and a timing line for 1, 10 and 50 avatars.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/avatar_runtime/bvh_skeleton.h"
#include "avateer/avatar_runtime/scene.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

constexpr int kWidth = 320, kHeight = 240;

std::optional<render::Device> egl_device(std::string* why) {
  auto made = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = kWidth, .height = kHeight});
  if (!made) {
    *why = made.error().message();
    return std::nullopt;
  }
  return std::move(made).value();
}

#define AVATEER_REQUIRE_EGL(device)                               \
  std::string why_no_egl;                                         \
  std::optional<render::Device> device = egl_device(&why_no_egl); \
  if (!device) GTEST_SKIP() << "no EGL surfaceless context here: " << why_no_egl

// Foreground: pixels that differ from the clear colour (the scene's default background).
cv::Mat foreground(const cv::Mat& bgr) {
  const Eigen::Vector4f bg = SceneOptions{}.background;
  const cv::Scalar b(bg[2] * 255, bg[1] * 255, bg[0] * 255);
  cv::Mat diff, mask;
  cv::absdiff(bgr, b, diff);
  cv::Mat gray;
  cv::transform(diff, gray, cv::Matx13f(1, 1, 1));
  cv::threshold(gray, mask, 24, 255, cv::THRESH_BINARY);
  mask.convertTo(mask, CV_8U);
  return mask;
}

struct Silhouette {
  double area = 0;  // fraction of the picture
  cv::Rect box;
  cv::Point2d centroid;
};

Silhouette silhouette(const cv::Mat& bgr) {
  const cv::Mat mask = foreground(bgr);
  Silhouette s;
  const cv::Moments m = cv::moments(mask, true);
  s.area = m.m00 / (mask.rows * mask.cols);
  if (m.m00 > 0) s.centroid = {m.m10 / m.m00, m.m01 / m.m00};
  s.box = cv::boundingRect(mask);
  return s;
}

cv::Mat draw(render::Device& device, AvatarScene& scene, const SceneCamera& camera) {
  const Status s = scene.draw(device, camera);
  EXPECT_TRUE(s) << s.error().message();
  auto pixels = device.read_pixels(render::PixelFormat::kBgr);
  EXPECT_TRUE(pixels) << pixels.error().message();
  return pixels ? *pixels : cv::Mat();
}

// The capsule man's bind skeleton as a person facing the sensor would give it, with the arms down.
schema::SkeletonFrame arms_down(const Avatar& a) {
  schema::SkeletonFrame f;
  const RetargetRig rig = retarget_rig(a);
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3f p = *rig.bind_positions[j];
    f.joints[j].position = Eigen::Vector3f(-p.x(), p.y(), -p.z());
    f.joints[j].confidence = 1;
  }
  for (auto [s, e, w] : {std::tuple{4, 5, 6}, std::tuple{8, 9, 10}}) {
    const Eigen::Vector3f shoulder = f.joints[s].position;
    f.joints[e].position = shoulder + Eigen::Vector3f(0, -0.27f, 0);
    f.joints[w].position = shoulder + Eigen::Vector3f(0, -0.51f, 0.05f);
  }
  return f;
}

TEST(SceneGl, GpuAndCpuSkinningDrawTheSamePicture) {
  AVATEER_REQUIRE_EGL(device);
  auto man = std::make_shared<const Avatar>(capsule_man_avatar());
  cv::Mat shots[2];
  for (int cpu = 0; cpu < 2; ++cpu) {
    SceneOptions o;
    o.gpu_skinning = cpu == 0;
    AvatarScene scene(o);
    ASSERT_TRUE(scene.add_user("a", man));
    ASSERT_TRUE(scene.add_user("b", man));
    ASSERT_TRUE(scene.set_skeleton("a", arms_down(*man), 0));
    scene.update(0);
    shots[cpu] = draw(*device, scene, scene.default_camera(static_cast<float>(kWidth) / kHeight));
    EXPECT_EQ(scene.last_draw().gpu_skinned, cpu ? 0u : 2u);
  }
  const Silhouette s = silhouette(shots[0]);
  EXPECT_GT(s.area, 0.02);
  EXPECT_GT(s.box.height, kHeight / 2);
  cv::Mat diff;
  cv::absdiff(shots[0], shots[1], diff);
  const double mean = cv::mean(diff)[0] + cv::mean(diff)[1] + cv::mean(diff)[2];
  EXPECT_LT(mean, 0.5) << "GPU and CPU skinning disagree";
  const cv::Mat mask_gpu = foreground(shots[0]), mask_cpu = foreground(shots[1]);
  cv::Mat x;
  cv::bitwise_xor(mask_gpu, mask_cpu, x);
  EXPECT_LT(cv::countNonZero(x), cv::countNonZero(mask_gpu) / 100 + 10);
}

// The walk retargeted onto `avatar_file` and drawn at 8 frames spread over the clip, with a camera
// that frames the whole walk (as avateer-view offline does).
void walk_moves(const std::string& avatar_name) {
  AVATEER_REQUIRE_DATA(bvh, "body/bvh/cmu_131/131_01.bvh");
  AVATEER_REQUIRE_DATA(glb, "avatars/" + avatar_name + ".glb");
  AVATEER_REQUIRE_EGL(device);
  AvatarOptions ao;
  const std::filesystem::path map = avateer::testing::source_root() / "bone-maps" / (avatar_name + ".json");
  if (std::filesystem::exists(map)) ao.bone_map = map;
  auto loaded = load_avatar(glb, ao);
  ASSERT_TRUE(loaded) << loaded.error().message();
  auto avatar = std::make_shared<const Avatar>(std::move(loaded).value());
  auto clip = read_bvh_skeleton(bvh, {.turn_degrees = 180});
  ASSERT_TRUE(clip) << clip.error().message();
  ASSERT_GT(clip->frames.size(), 100u);

  AvatarScene scene;
  ASSERT_TRUE(scene.add_user("walker", avatar));
  Eigen::AlignedBox3f walk;
  walk.setEmpty();
  std::vector<double> times;
  for (const auto& f : clip->frames) {
    const double t = static_cast<double>(f.capture_time_ns) * 1e-9;
    ASSERT_TRUE(scene.set_skeleton("walker", f, t));
    scene.update(t);
    walk.extend(scene.bounds());
  }
  AvatarScene fresh;
  ASSERT_TRUE(fresh.add_user("walker", avatar));
  const SceneCamera camera = frame_box(walk, static_cast<float>(kWidth) / kHeight);
  std::vector<Silhouette> seen;
  const std::size_t n = clip->frames.size();
  for (int k = 0; k < 8; ++k) {
    const std::size_t i = (n - 1) * k / 7;
    const double t = static_cast<double>(clip->frames[i].capture_time_ns) * 1e-9;
    // Every frame up to i, so the retargeter's state is what a live run would have.
    for (std::size_t j = i == 0 ? 0 : (n - 1) * (k - 1) / 7 + 1; j <= i; ++j) {
      ASSERT_TRUE(fresh.set_skeleton("walker", clip->frames[j], static_cast<double>(clip->frames[j].capture_time_ns) * 1e-9));
    }
    fresh.update(t);
    const cv::Mat shot = draw(*device, fresh, camera);
    EXPECT_EQ(fresh.last_draw().gpu_skinned, avatar->parts.size());
    const Silhouette s = silhouette(shot);
    seen.push_back(s);
    // Non-empty and of a plausible size: a standing figure, not a speck and not the whole picture.
    EXPECT_GT(s.area, 0.002) << avatar_name << " frame " << i;
    EXPECT_LT(s.area, 0.5) << avatar_name << " frame " << i;
    EXPECT_GT(s.box.height, kHeight / 8) << avatar_name << " frame " << i;
    EXPECT_GT(s.box.height, s.box.width / 2) << avatar_name << " frame " << i << ": a walker is taller than wide";
    if (::testing::Test::HasFailure()) {
      cv::imwrite(::testing::TempDir() + "scene_gl_" + avatar_name + "_" + std::to_string(i) + ".png", shot);
    }
  }
  double moved = 0;
  for (std::size_t k = 1; k < seen.size(); ++k) {
    moved = std::max({moved, cv::norm(seen[k].centroid - seen[0].centroid), std::abs(double(seen[k].box.x - seen[0].box.x)),
                      std::abs(double(seen[k].box.width - seen[0].box.width))});
  }
  EXPECT_GT(moved, 5.0) << avatar_name << ": the silhouette should move across the walk";
  std::printf("%s: silhouette centroid from (%.0f, %.0f) to (%.0f, %.0f), largest change %.0f px\n", avatar_name.c_str(), seen.front().centroid.x,
              seen.front().centroid.y, seen.back().centroid.x, seen.back().centroid.y, moved);
}

TEST(SceneGlData, CmuWalkOnCesiumManMoves) { walk_moves("CesiumMan"); }
TEST(SceneGlData, CmuWalkOnRobotExpressiveMoves) { walk_moves("RobotExpressive"); }

// Frames per second offscreen at 640 x 360 for 1, 10 and 50 users of one avatar, each posed from a
// different frame of a clip (update + draw + read-back-free finish): printed, not asserted.
TEST(SceneGlData, Throughput) {
  AVATEER_REQUIRE_EGL(device);
  ASSERT_TRUE(device->resize(640, 360));
  std::shared_ptr<const Avatar> avatar = std::make_shared<const Avatar>(capsule_man_avatar());
  std::string name = "capsule man";
  const std::filesystem::path glb = avateer::testing::shared_data("avatars/CesiumMan.glb");
  const std::filesystem::path map = avateer::testing::source_root() / "bone-maps" / "CesiumMan.json";
  if (!glb.empty() && std::filesystem::exists(map)) {
    auto loaded = load_avatar(glb, {.bone_map = map});
    if (loaded) {
      avatar = std::make_shared<const Avatar>(std::move(loaded).value());
      name = "CesiumMan";
    }
  }
  std::vector<schema::SkeletonFrame> frames;
  const std::filesystem::path bvh = avateer::testing::shared_data("body/bvh/cmu_131/131_01.bvh");
  if (!bvh.empty()) {
    if (auto clip = read_bvh_skeleton(bvh, {.turn_degrees = 180})) frames = clip->frames;
  }
  if (frames.empty()) frames.push_back(arms_down(*avatar));
  for (bool gpu : {true, false}) {
    for (int users : {1, 10, 50}) {
      SceneOptions o;
      o.gpu_skinning = gpu;
      AvatarScene scene(o);
      for (int u = 0; u < users; ++u) ASSERT_TRUE(scene.add_user("u" + std::to_string(100 + u), avatar));
      const int kFrames = 30;
      double seconds = 0;
      for (int i = -5; i < kFrames; ++i) {  // 5 warm-up frames
        const auto t0 = std::chrono::steady_clock::now();
        int u = 0;
        for (const std::string& user : scene.user_names()) {
          auto f = frames[static_cast<std::size_t>(std::max(i, 0) + 7 * u++) % frames.size()];
          f.sequence = static_cast<std::uint64_t>(i + 5);
          ASSERT_TRUE(scene.set_skeleton(user, f, (i + 5) / 30.0));
        }
        scene.update((i + 5) / 30.0);
        ASSERT_TRUE(scene.draw(*device, scene.default_camera(640.0f / 360.0f)));
        auto px = device->read_pixels(render::PixelFormat::kBgr);  // waits for the GPU to finish
        ASSERT_TRUE(px);
        if (i >= 0) seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      std::printf("throughput %s, %s skinning, %2d users: %.1f fps (%.2f ms per frame) on %s\n", name.c_str(), gpu ? "GPU" : "CPU", users,
                  kFrames / seconds, 1000 * seconds / kFrames, device->description().c_str());
    }
  }
}

}  // namespace
}  // namespace avateer::avatar
