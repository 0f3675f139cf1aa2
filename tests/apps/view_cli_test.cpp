// avateer-view run as a user runs it. Built twice: without AVATEER_VIEW_GL, the bad inputs (each
// error names the file or the option; nothing is drawn, no GPU needed; label unit); with it, the
// offline mode on a hand-written BVH clip writes N PNG frames into a new folder plus a contact
// sheet, and on the CMU walk with the default avatar (labels gl, data; skipped without EGL).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "run_program.h"
#include "testing.h"
#ifdef AVATEER_VIEW_GL
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <chrono>
#include <thread>
#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/assets.h"
#include "avateer/net/client.h"
#include "avateer/net/presence.h"
#include "avateer/net/server.h"
#include "avateer/render/device.h"
#endif

namespace avateer {
namespace {

namespace fs = std::filesystem;
using avateer::testing::describe;
using avateer::testing::run_program;
using avateer::testing::ScratchDir;

const std::string kView = AVATEER_VIEW_BIN;

// A small Mixamo-named BVH in metres: a figure 1.7 m tall swinging its legs and one arm while it
// moves forward, `frames` frames at 30 fps.
std::string walking_bvh(int frames) {
  std::ostringstream s;
  auto joint = [&](const char* kind, const char* name, double x, double y, double z) {
    s << kind << " " << name << "\n{\nOFFSET " << x << " " << y << " " << z << "\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  };
  s << "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0.95 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  joint("JOINT", "Spine", 0, 0.25, 0);
  joint("JOINT", "Neck", 0, 0.25, 0);
  joint("JOINT", "Head", 0, 0.1, 0);
  s << "End Site\n{\nOFFSET 0 0.15 0\n}\n}\n";
  for (int side : {1, -1}) {
    const std::string p = side > 0 ? "Left" : "Right";
    joint("JOINT", (p + "Shoulder").c_str(), 0.04 * side, -0.03, 0);
    joint("JOINT", (p + "Arm").c_str(), 0.15 * side, 0, 0);
    joint("JOINT", (p + "ForeArm").c_str(), 0.27 * side, 0, 0);
    joint("JOINT", (p + "Hand").c_str(), 0.24 * side, 0, 0);
    s << "End Site\n{\nOFFSET " << 0.1 * side << " 0 0\n}\n}\n}\n}\n}\n";
  }
  s << "}\n}\n";  // Neck, Spine
  for (int side : {1, -1}) {
    const std::string p = side > 0 ? "Left" : "Right";
    joint("JOINT", (p + "UpLeg").c_str(), 0.09 * side, -0.03, 0);
    joint("JOINT", (p + "Leg").c_str(), 0, -0.42, 0);
    joint("JOINT", (p + "Foot").c_str(), 0, -0.42, 0);
    s << "End Site\n{\nOFFSET 0 -0.05 0.15\n}\n}\n}\n}\n";
  }
  s << "}\nMOTION\nFrames: " << frames << "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    const double swing = 30 * std::sin(f * 0.4);
    s << "0 0.95 " << 0.03 * f << " 0 0 0";  // root
    s << " 0 0 0  0 0 0  0 0 0";             // spine, neck, head
    // Left arm: collar, shoulder (raised and lowered about Z), elbow, wrist; right arm still.
    s << " 0 0 0  " << -60 + swing << " 0 0  0 0 0  0 0 0";
    s << " 0 0 0  70 0 0  0 0 0  0 0 0";
    // Legs: hips swing about X in opposition, knees bend.
    s << " 0 " << swing << " 0  0 " << std::abs(swing) << " 0  0 0 0";
    s << " 0 " << -swing << " 0  0 " << std::abs(swing) << " 0  0 0 0";
    s << "\n";
  }
  return s.str();
}

fs::path write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

#ifndef AVATEER_VIEW_GL

TEST(ViewCli, AMissingClipIsNamed) {
  ScratchDir dir;
  const auto run =
      run_program(kView, {"--bvh", (dir / "nowhere.bvh").string(), "--avatar", "capsule", "--offscreen", (dir / "out").string()}, dir.path());
  ASSERT_TRUE(run.exited) << describe(run);
  EXPECT_EQ(run.status, 1) << run.err;
  EXPECT_NE(run.err.find("nowhere.bvh"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "out"));  // nothing drawn
}

TEST(ViewCli, AMalformedBvhIsNamedWithItsLine) {
  ScratchDir dir;
  const fs::path bad = write(dir / "broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\n");
  const auto run = run_program(kView, {"--bvh", bad.string(), "--avatar", "capsule", "--offscreen", (dir / "out").string()}, dir.path());
  ASSERT_TRUE(run.exited) << describe(run);
  EXPECT_EQ(run.status, 1) << run.err;
  EXPECT_NE(run.err.find("broken.bvh"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("line"), std::string::npos) << run.err;
}

TEST(ViewCli, AMissingAvatarIsNamed) {
  ScratchDir dir;
  const fs::path clip = write(dir / "walk.bvh", walking_bvh(5));
  const auto run = run_program(
      kView, {"--bvh", clip.string(), "--units", "m", "--avatar", (dir / "ghost.glb").string(), "--offscreen", (dir / "out").string()}, dir.path());
  ASSERT_TRUE(run.exited) << describe(run);
  EXPECT_EQ(run.status, 1) << run.err;
  EXPECT_NE(run.err.find("ghost.glb"), std::string::npos) << run.err;
}

TEST(ViewCli, InconsistentOptionsAreRefused) {
  ScratchDir dir;
  const fs::path clip = write(dir / "walk.bvh", walking_bvh(5));
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{"--offscreen", (dir / "o").string()}, "--room"},
      {{"--bvh", clip.string()}, "--offscreen"},
      {{"--bvh", clip.string(), "--room", "lab", "--offscreen", (dir / "o").string()}, "--room"},
      {{"--kinect", clip.string(), "--offscreen", (dir / "o").string()}, "--kinect-format"},
      {{"--kinect", clip.string(), "--kinect-format", "nope", "--offscreen", (dir / "o").string()}, "--kinect-format"},
      {{"--bvh", clip.string(), "--size", "12by5", "--offscreen", (dir / "o").string()}, "--size"},
      {{"--bvh", clip.string(), "--units", "furlong", "--offscreen", (dir / "o").string()}, "units"},
      {{"--room", "lab", "--window", "--offscreen", (dir / "o").string()}, "--window/--offscreen"},
  };
  for (const Case& c : cases) {
    const auto run = run_program(kView, c.args, dir.path());
    ASSERT_TRUE(run.exited) << describe(run);
    EXPECT_NE(run.status, 0) << c.expect;
    EXPECT_NE(run.err.find(c.expect), std::string::npos) << "expected \"" << c.expect << "\" in: " << run.err;
  }
}

#else  // AVATEER_VIEW_GL

std::size_t count_pngs(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png";
  return n;
}

bool egl_available(std::string* why) {
  auto d = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = 16, .height = 16});
  if (!d) *why = d.error().message();
  return d.ok();
}

#define AVATEER_REQUIRE_EGL() \
  std::string why_no_egl;     \
  if (!egl_available(&why_no_egl)) GTEST_SKIP() << "no EGL surfaceless context: " << why_no_egl

TEST(ViewCliGl, OfflineWritesNFramesIntoANewFolder) {
  AVATEER_REQUIRE_EGL();
  ScratchDir dir;
  const fs::path clip = write(dir / "walk.bvh", walking_bvh(20));
  const fs::path out = dir / "new" / "frames";
  const auto run = run_program(kView,
                               {"--bvh", clip.string(), "--units", "m", "--avatar", "capsule", "--offscreen", out.string(), "--frames", "12",
                                "--size", "160x120", "--contact-sheet", (dir / "sheet.png").string(), "--sheet-frames", "6"},
                               dir.path());
  ASSERT_TRUE(run.exited) << describe(run);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("frames 12  written 12"), std::string::npos) << run.out;
  ASSERT_TRUE(fs::is_directory(out));
  EXPECT_EQ(count_pngs(out), 12u);
  const cv::Mat first = cv::imread((out / "frame_00000.png").string()), last = cv::imread((out / "frame_00011.png").string());
  ASSERT_FALSE(first.empty());
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(first.size(), cv::Size(160, 120));
  cv::Mat diff;
  cv::absdiff(first, last, diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 50) << "the figure moves between the first and the last frame";
  const cv::Mat sheet = cv::imread((dir / "sheet.png").string());
  ASSERT_FALSE(sheet.empty());
  EXPECT_GT(sheet.cols, 3 * 320);  // a grid of thumbnails
}

// A face recording as avateer-track writes one: FaceFrames of the default template seen by a
// pinhole camera, the head turning left and right, and a TextureFrame (a green and magenta
// picture) every 5 frames.
void write_face_recording(const fs::path& path, int frames) {
  const face::FaceTemplate t = face::generate_default_template({.blendshapes = false});
  schema::Recording r;
  r.header.patterns = {"avateer.lab.*.*"};
  cv::Mat picture(480, 640, CV_8UC3, cv::Scalar(40, 200, 40));
  cv::rectangle(picture, {0, 0, 640, 240}, cv::Scalar(200, 40, 200), cv::FILLED);
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", picture, jpeg));
  for (int i = 0; i < frames; ++i) {
    schema::Pose pose;
    pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4 * std::sin(i * 0.3), Eigen::Vector3d::UnitY()));
    pose.translation = {0, 0.02, -0.6};
    schema::Camera cam;
    cam.focal_px = 640;
    cam.principal_px = {319.5, 239.5};
    schema::FaceFrame f;
    f.user = "alice";
    f.sequence = static_cast<std::uint64_t>(i);
    f.capture_time_ns = static_cast<std::int64_t>(i) * 33'333'333;
    f.image_width = 640;
    f.image_height = 480;
    f.template_id = t.manifest.id;
    f.landmarks = face::project(t.neutral, pose, cam).pixels;
    schema::HeadPose hp;
    hp.rotation = pose.rotation.cast<float>();
    hp.translation = pose.translation.cast<float>();
    f.head_pose = hp;
    r.messages.push_back({"avateer.lab.alice.face", f.capture_time_ns, schema::encode_face_frame(f).value()});
    if (i % 5 == 0) {
      r.messages.push_back(
          {"avateer.lab.alice.texture", f.capture_time_ns + 1000, schema::encode_texture_frame({"alice", f.sequence, jpeg}).value()});
    }
  }
  ASSERT_TRUE(schema::write_recording(path, r));
}

TEST(ViewCliGl, AFaceRecordingPutsTheTexturedFaceOnTheAvatar) {
  AVATEER_REQUIRE_EGL();
  ScratchDir dir;
  const fs::path clip = write(dir / "walk.bvh", walking_bvh(20));
  write_face_recording(dir / "face.avrec", 20);
  for (const char* name : {"with", "without"}) {
    std::vector<std::string> args = {"--bvh",       clip.string(),         "--units", "m",       "--avatar", "capsule",
                                     "--offscreen", (dir / name).string(), "--size",  "240x240", "--no-hud"};
    if (std::string(name) == "with") {
      args.push_back("--face-recording");
      args.push_back((dir / "face.avrec").string());
    }
    const auto run = run_program(kView, args, dir.path());
    ASSERT_TRUE(run.exited) << describe(run);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(count_pngs(dir / name), 20u);
  }
  // The texture's green shows on the face in every frame after the first texture, never without.
  auto green = [](const cv::Mat& bgr) {
    int n = 0;
    for (int r = 0; r < bgr.rows; ++r) {
      for (int c = 0; c < bgr.cols; ++c) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
        n += p[1] > 90 && p[1] > p[0] + 50 && p[1] > p[2] + 50;
      }
    }
    return n;
  };
  for (int i : {1, 10, 19}) {
    char file[32];
    std::snprintf(file, sizeof file, "frame_%05d.png", i);
    const cv::Mat with = cv::imread((dir / "with" / file).string()), without = cv::imread((dir / "without" / file).string());
    ASSERT_FALSE(with.empty());
    EXPECT_GT(green(with), 20) << file;
    EXPECT_EQ(green(without), 0) << file;
  }
  if (::testing::Test::HasFailure()) fs::copy(dir / "with", ::testing::TempDir() + "view_face_frames", fs::copy_options::recursive);
}

// A standing person facing the sensor (camera space: metres, +Y up, the person's left at the
// smaller x), waving the left forearm with phase `t`.
schema::SkeletonFrame standing(const std::string& user, std::uint64_t sequence, double t) {
  schema::SkeletonFrame f;
  f.user = user;
  f.sequence = sequence;
  f.capture_time_ns = net::monotonic_ns();  // the capturer's monotonic clock, as a real one
  const float z = 2.0f;
  const Eigen::Vector3f p[17] = {
      {0, 0.95f, z},
      {0, 1.45f, z},
      {0, 1.55f, z},
      {-0.04f, 1.42f, z},
      {-0.19f, 1.42f, z},
      {-0.2f, 1.15f, z},
      {-0.2f + 0.2f * static_cast<float>(std::sin(t)), 0.95f, z - 0.1f},
      {0.04f, 1.42f, z},
      {0.19f, 1.42f, z},
      {0.2f, 1.15f, z},
      {0.2f, 0.9f, z},
      {-0.09f, 0.92f, z},
      {-0.09f, 0.5f, z},
      {-0.09f, 0.08f, z},
      {0.09f, 0.92f, z},
      {0.09f, 0.5f, z},
      {0.09f, 0.08f, z},
  };
  for (int j = 0; j < 17; ++j) {
    f.joints[j].position = p[j];
    f.joints[j].confidence = 1;
  }
  return f;
}

// Waits (up to 20 s) until the view has subscribed: it prints "room <room> ..." once it has.
bool wait_until_ready(const avateer::testing::SpawnedProgram& p) {
  for (int i = 0; i < 400; ++i) {
    std::ifstream in(p.err);
    std::stringstream text;
    text << in.rdbuf();
    if (text.str().find("avateer-view: room ") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// Live: a private nats-server; alice announces herself and publishes her body for 3 s, then stops
// (presence reports her gone 3 s later); bob publishes a body without announcing from 1 s to 2.5 s
// (removed after --timeout). The view draws them while they come and go.
TEST(ViewCliGl, LiveUsersJoinAndLeave) {
  AVATEER_REQUIRE_EGL();
  auto server = net::LocalServer::start();
  if (!server) GTEST_SKIP() << "no nats-server here: " << server.error().message();
  ScratchDir dir;
  const auto view = avateer::testing::spawn_program(
      kView,
      {"--room", "lab", "--nats", server->url(), "--offscreen", (dir / "live").string(), "--seconds", "8", "--fps", "10", "--timeout", "2",
       "--avatar", "capsule", "--size", "320x180", "--contact-sheet", (dir / "live.png").string()},
      dir.path());
  ASSERT_GT(view.pid, 0);
  ASSERT_TRUE(wait_until_ready(view));
  {
    auto client = net::Client::connect(server->url());
    ASSERT_TRUE(client) << client.error().message();
    schema::ChannelAnnounce a;
    a.user = "alice";
    a.room = "lab";
    a.streams = {schema::StreamKind::kBody};
    a.wall_clock_offset_ns = net::wall_clock_offset_ns();
    std::optional<net::Announcer> announcer;
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0;; ++i) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (t > 3.0) break;
      if (!announcer && t > 0.5) {  // after the view has subscribed
        auto started = net::Announcer::start(*client, a);
        ASSERT_TRUE(started) << started.error().message();
        announcer.emplace(std::move(started).value());
      }
      if (announcer) {
        ASSERT_TRUE(client->publish_body("lab", standing("alice", i, t * 3)));
      }
      if (t > 1.0 && t < 2.5) {
        ASSERT_TRUE(client->publish_body("lab", standing("bob", i, t * 5)));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(33));
    }
  }
  const auto run = avateer::testing::wait_program(view);
  ASSERT_TRUE(run.exited) << describe(run);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("joined alice"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("joined bob"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("removed bob (timed out)"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("removed alice (left)"), std::string::npos) << run.err;
  EXPECT_NE(run.out.find("users 0"), std::string::npos) << run.out;
  EXPECT_GE(count_pngs(dir / "live"), 50u);
  EXPECT_TRUE(fs::exists(dir / "live.png"));
}

// Live, a face with a template the view does not have: the announce lists it as two assets (as
// avateer-track's does), the view fetches them, rebuilds the FaceFrames' face with it (Algorithm 2)
// and draws it with the TextureFrame's colour.
TEST(ViewCliGl, LiveFetchesTheAnnouncedTemplateAndDrawsTheTexturedFace) {
  AVATEER_REQUIRE_EGL();
  auto server = net::LocalServer::start();
  if (!server) GTEST_SKIP() << "no nats-server here: " << server.error().message();
  ScratchDir dir;
  face::FaceTemplate t = face::generate_default_template({.density = 0.5, .blendshapes = false});
  t.manifest.id = "alice-face";
  ASSERT_TRUE(face::save_template(t, dir / "alice-face.glb"));
  const face::FaceTemplate saved = face::load_template(dir / "alice-face.manifest.json").value();
  const auto view =
      avateer::testing::spawn_program(kView,
                                      {"--room", "lab", "--nats", server->url(), "--offscreen", (dir / "live").string(), "--seconds", "5", "--fps",
                                       "10", "--avatar", "capsule", "--size", "240x240", "--no-hud", "--asset-cache", (dir / "cache").string()},
                                      dir.path());
  ASSERT_GT(view.pid, 0);
  ASSERT_TRUE(wait_until_ready(view));
  {
    auto client = net::Client::connect(server->url());
    ASSERT_TRUE(client) << client.error().message();
    auto assets = net::AssetServer::start(*client, "lab", "alice");
    ASSERT_TRUE(assets) << assets.error().message();
    schema::ChannelAnnounce a;
    a.user = "alice";
    a.room = "lab";
    a.streams = {schema::StreamKind::kBody, schema::StreamKind::kFace, schema::StreamKind::kTexture};
    a.template_id = "alice-face";
    a.wall_clock_offset_ns = net::wall_clock_offset_ns();
    for (const char* file : {"alice-face.glb", "alice-face.manifest.json"}) {
      const std::string bytes = schema::read_file(dir / file, 64 << 20).value();
      auto info = assets->add(file, std::string(file).find("manifest") != std::string::npos ? "template-manifest" : "template",
                              std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
      ASSERT_TRUE(info) << info.error().message();
      a.assets.push_back(*info);
    }
    cv::Mat green(480, 640, CV_8UC3, cv::Scalar(30, 200, 30));
    std::vector<std::uint8_t> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", green, jpeg));
    schema::Camera cam;
    cam.model = schema::CameraModel::kWeakPerspective;
    cam.focal_px = 1500;
    cam.principal_px = {320, 250};
    std::optional<net::Announcer> announcer;
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0;; ++i) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (s > 4.0) break;
      if (!announcer && s > 0.5) {
        auto started = net::Announcer::start(*client, a);
        ASSERT_TRUE(started) << started.error().message();
        announcer.emplace(std::move(started).value());
      }
      if (announcer) {
        ASSERT_TRUE(client->publish_body("lab", standing("alice", i, s)));
        schema::FaceFrame f;
        f.user = "alice";
        f.sequence = i;
        f.capture_time_ns = net::monotonic_ns();
        f.image_width = 640;
        f.image_height = 480;
        f.template_id = "alice-face";
        f.landmarks = face::project(saved.neutral, schema::Pose{}, cam).pixels;
        ASSERT_TRUE(client->publish_face("lab", f));
        ASSERT_TRUE(client->publish_texture("lab", {"alice", i, jpeg}));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const auto run = avateer::testing::wait_program(view);
    ASSERT_TRUE(run.exited) << describe(run);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_NE(run.err.find("face template alice-face from its announce (" + std::to_string(saved.vertex_count()) + " vertices)"), std::string::npos)
        << run.err;
    EXPECT_GE(assets->stats().chunks_served, 2u);
  }
  // The last frames show the green face.
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(dir / "live")) frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  ASSERT_GE(frames.size(), 20u);
  const cv::Mat last = cv::imread(frames[frames.size() - 5].string());
  int green = 0;
  for (int r = 0; r < last.rows; ++r) {
    for (int c = 0; c < last.cols; ++c) {
      const cv::Vec3b p = last.at<cv::Vec3b>(r, c);
      green += p[1] > 90 && p[1] > p[0] + 50 && p[1] > p[2] + 50;
    }
  }
  EXPECT_GT(green, 20) << frames[frames.size() - 5];
}

// Live, an avatar the announce offers (kind "avatar"): fetched into the cache and used.
TEST(ViewCliGl, LiveFetchesTheAnnouncedAvatar) {
  AVATEER_REQUIRE_DATA(glb, "avatars/CesiumMan.glb");
  AVATEER_REQUIRE_EGL();
  auto server = net::LocalServer::start();
  if (!server) GTEST_SKIP() << "no nats-server here: " << server.error().message();
  ScratchDir dir;
  const auto view =
      avateer::testing::spawn_program(kView,
                                      {"--room", "lab", "--nats", server->url(), "--offscreen", (dir / "live").string(), "--seconds", "4", "--fps",
                                       "10", "--avatar", "capsule", "--size", "160x120", "--asset-cache", (dir / "cache").string()},
                                      dir.path());
  ASSERT_GT(view.pid, 0);
  ASSERT_TRUE(wait_until_ready(view));
  {
    auto client = net::Client::connect(server->url());
    ASSERT_TRUE(client) << client.error().message();
    auto assets = net::AssetServer::start(*client, "lab", "bob");
    ASSERT_TRUE(assets) << assets.error().message();
    const std::string bytes = schema::read_file(glb, 64 << 20).value();
    auto info = assets->add("CesiumMan.glb", "avatar", std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    ASSERT_TRUE(info) << info.error().message();
    schema::ChannelAnnounce a;
    a.user = "bob";
    a.room = "lab";
    a.streams = {schema::StreamKind::kBody};
    a.avatar_id = "CesiumMan.glb";
    a.assets = {*info};
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    auto announcer = net::Announcer::start(*client, a);
    ASSERT_TRUE(announcer) << announcer.error().message();
    for (std::uint64_t i = 0; i < 60; ++i) {
      ASSERT_TRUE(client->publish_body("lab", standing("bob", i, i * 0.1)));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const auto run = avateer::testing::wait_program(view);
    ASSERT_TRUE(run.exited) << describe(run);
    ASSERT_EQ(run.status, 0) << run.err;
    // "joined bob (<cache>/...)", or, when a body frame beat the announce, "joined bob (capsule-man)"
    // then "updated bob (<cache>/...)".
    EXPECT_NE(run.err.find(" bob (" + (dir / "cache").string()), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("CesiumMan.glb)"), std::string::npos) << run.err;
    EXPECT_GE(assets->stats().chunks_served, 1u);
  }
}

TEST(ViewCliGl, OfflineCmuWalkOnTheDefaultAvatar) {
  AVATEER_REQUIRE_DATA(bvh, "body/bvh/cmu_131/131_01.bvh");
  AVATEER_REQUIRE_EGL();
  ScratchDir dir;
  const auto run = run_program(
      kView,
      {"--bvh", bvh.string(), "--offscreen", (dir / "walk").string(), "--frames", "30", "--size", "320x240", "--video", (dir / "walk.avi").string()},
      dir.path());
  ASSERT_TRUE(run.exited) << describe(run);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(count_pngs(dir / "walk"), 30u);
  EXPECT_NE(run.err.find("CesiumMan"), std::string::npos) << "the default avatar is CesiumMan when the data is there: " << run.err;
  EXPECT_GT(fs::file_size(dir / "walk.avi"), 1000u);
}

#endif

}  // namespace
}  // namespace avateer
