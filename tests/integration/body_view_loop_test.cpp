// The body loop through the network (labels net, gl): on a private nats-server, avateer-view live
// (--offscreen, --frames N) starts first and waits for the room; then avateer-body publishes the
// generated walk (--synthetic; no data needed) or the CMU walk (--bvh, when the shared data is
// there) into that room in real time. The view writes its N frames, and once the body arrives the
// avatar is in them, and it moves: its silhouette changes from frame to frame.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "avateer/net/server.h"
#include "avateer/render/device.h"
#include "net_test_support.h"
#include "run_program.h"
#include "testing.h"

namespace avateer {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using avateer::testing::describe;
using avateer::testing::ScratchDir;
using avateer::testing::spawn_program;
using avateer::testing::wait_program;

const std::string kBody = AVATEER_BODY_BIN;
const std::string kView = AVATEER_VIEW_BIN;
constexpr int kFrames = 75;  // 2.5 s at the view's 30 fps

bool egl_available(std::string* why) {
  auto d = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = 16, .height = 16});
  if (!d) *why = d.error().message();
  return d.ok();
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The silhouette of one frame: everything that is not the background (the corner's colour).
struct Silhouette {
  int pixels = 0;
  cv::Rect box;
  cv::Point2d centroid;
  cv::Mat mask;
};
Silhouette silhouette(const cv::Mat& bgr) {
  Silhouette s;
  const cv::Vec3b bg = bgr.at<cv::Vec3b>(0, 0);
  cv::Mat d;
  cv::absdiff(bgr, cv::Scalar(bg[0], bg[1], bg[2]), d);
  std::vector<cv::Mat> ch;
  cv::split(d, ch);
  s.mask = cv::max(cv::max(ch[0], ch[1]), ch[2]) > 12;
  s.pixels = cv::countNonZero(s.mask);
  if (s.pixels == 0) return s;
  s.box = cv::boundingRect(s.mask);
  const cv::Moments m = cv::moments(s.mask, true);
  s.centroid = {m.m10 / m.m00, m.m01 / m.m00};
  return s;
}

// Runs the loop: the view first, then the body with `body_args` once the view is subscribed.
void run_loop(const std::vector<std::string>& body_args, const std::string& what) {
  std::string why;
  if (!egl_available(&why)) GTEST_SKIP() << "no EGL surfaceless context: " << why;
  ScratchDir dir;
  auto server = net::LocalServer::start(net::testing::server_options());
  ASSERT_TRUE(server) << server.error().message();
  fs::create_directories(dir / "view");
  fs::create_directories(dir / "body");
  const fs::path frames = dir / "frames";

  const auto view = spawn_program(kView,
                                  {"--room", "loop", "--nats", server->url(), "--offscreen", frames.string(), "--frames", std::to_string(kFrames),
                                   "--size", "320x240", "--no-hud", "--asset-cache", (dir / "cache").string()},
                                  dir / "view");
  ASSERT_GT(view.pid, 0) << "cannot start " << kView;
  // Subscribed once it names its room (it prints that after subscribing and opening its output).
  const bool ready = net::testing::wait_until([&] { return slurp(view.err).find("avateer-view: room loop") != std::string::npos; }, 20s);
  std::vector<std::string> args = body_args;
  args.insert(args.end(), {"--user", "walker", "--room", "loop", "--nats", server->url()});
  const auto body = spawn_program(kBody, args, dir / "body");
  ASSERT_GT(body.pid, 0) << "cannot start " << kBody;
  const auto v = wait_program(view);
  // The body has a few seconds more to publish than the view draws; stop it (SIGTERM: a clean end).
  if (!net::testing::process_gone(body.pid)) ::kill(body.pid, SIGTERM);
  const auto b = wait_program(body);
  ASSERT_TRUE(ready) << "avateer-view did not report its room: " << v.err;
  ASSERT_EQ(describe(v), "exited with 0") << "avateer-view --room loop --nats " << server->url() << " --offscreen ... --frames " << kFrames << ":\n"
                                          << v.err << v.out;
  EXPECT_EQ(describe(b), "exited with 0") << what << ":\n" << b.err << b.out;
  EXPECT_NE(v.out.find("frames " + std::to_string(kFrames) + "  written " + std::to_string(kFrames)), std::string::npos) << v.out;
  EXPECT_NE(v.err.find("joined walker"), std::string::npos) << v.err;

  // Every frame written; the avatar in the later ones (the body starts after the view).
  std::vector<Silhouette> seen;
  int first_with_avatar = -1;
  for (int i = 0; i < kFrames; ++i) {
    char file[32];
    std::snprintf(file, sizeof file, "frame_%05d.png", i);
    const cv::Mat img = cv::imread((frames / file).string());
    ASSERT_FALSE(img.empty()) << file << " missing";
    ASSERT_EQ(img.size(), cv::Size(320, 240));
    seen.push_back(silhouette(img));
    if (first_with_avatar < 0 && seen.back().pixels > 500) first_with_avatar = i;
  }
  ASSERT_GE(first_with_avatar, 0) << "no frame shows the avatar";
  EXPECT_LT(first_with_avatar, kFrames - 30) << "the avatar came late: frame " << first_with_avatar;
  // Once there, it stays, and it moves: its outline changes from frame to frame.
  int moved = 0;
  double centroid_travel = 0, box_change = 0;
  const int from = first_with_avatar + 3;  // past the first frames (the camera settles on the user)
  for (int i = from; i < kFrames; ++i) {
    const Silhouette& s = seen[static_cast<std::size_t>(i)];
    EXPECT_GT(s.pixels, 500) << "frame " << i << ": the avatar vanished";
    if (i == from) continue;
    const Silhouette& p = seen[static_cast<std::size_t>(i - 1)];
    cv::Mat changed;
    cv::bitwise_xor(s.mask, p.mask, changed);
    moved += cv::countNonZero(changed) > s.pixels / 100;
    centroid_travel += cv::norm(s.centroid - p.centroid);
    box_change = std::max(box_change, static_cast<double>(std::abs(s.box.width - seen[static_cast<std::size_t>(from)].box.width) +
                                                          std::abs(s.box.height - seen[static_cast<std::size_t>(from)].box.height)));
  }
  const int pairs = kFrames - from - 1;
  EXPECT_GT(moved, pairs / 2) << "the silhouette changed in " << moved << " of " << pairs << " frame pairs";
  EXPECT_GT(centroid_travel, 5.0) << "the centroid moved " << centroid_travel << " px in all";
  EXPECT_GE(box_change, 1.0) << "the silhouette's box never changed";
  std::printf(
      "%s: the avatar from frame %d of %d; the silhouette changed in %d of %d frame pairs, its centroid travelled %.1f px, its box changed by up to "
      "%.0f px\n",
      what.c_str(), first_with_avatar, kFrames, moved, pairs, centroid_travel, box_change);
  if (::testing::Test::HasFailure()) {
    const std::string keep = ::testing::TempDir() + "body_view_loop_frames";
    std::error_code ec;
    fs::copy(frames, keep, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
    std::cerr << "frames kept in " << keep << "\n";
  }
}

TEST(BodyViewLoop, ASyntheticWalkOnTheChannelMovesTheAvatar) { run_loop({"--synthetic", "--loop", "--quiet"}, "avateer-body --synthetic --loop"); }

TEST(BodyViewLoop, TheCmuWalkOnTheChannelMovesTheAvatar) {
  AVATEER_REQUIRE_DATA(bvh, "body/bvh/cmu_131/131_01.bvh");
  run_loop({"--bvh", bvh.string(), "--turn", "180", "--loop", "--quiet"}, "avateer-body --bvh 131_01.bvh --turn 180");
}

}  // namespace
}  // namespace avateer
