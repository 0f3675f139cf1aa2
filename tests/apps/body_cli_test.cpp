// avateer-body end to end, run as a user runs it. Built twice:
// - app_body (label data): --offline runs on the shared clips (per-frame lines, the guessed units,
//   --record then --replay, --mirror) and every kind of bad input;
// - app_body_net (label net, AVATEER_BODY_NET_TESTS): publishing in real time to a private
//   nats-server given with --nats, and through the shared server it joins without --nats.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <mutex>
#include <sstream>

#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "run_program.h"
#include "testing.h"
#ifdef AVATEER_BODY_NET_TESTS
#include "avateer/net/client.h"
#include "avateer/net/shared_server.h"
#include "net_test_support.h"
#endif

namespace avateer {
namespace {

namespace fs = std::filesystem;
using avateer::testing::describe;
using avateer::testing::run_program;
using avateer::testing::ScratchDir;

const std::string kBody = AVATEER_BODY_BIN;

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

#ifndef AVATEER_BODY_NET_TESTS

int count_lines_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0;
  return n;
}

// The body frames of a recording, decoded (and the subjects they came on).
std::vector<schema::SkeletonFrame> body_frames(const fs::path& p, std::vector<std::string>* subjects = nullptr) {
  auto r = schema::read_recording(p);
  EXPECT_TRUE(r) << r.error().message();
  std::vector<schema::SkeletonFrame> out;
  if (!r) return out;
  for (const auto& m : r->messages) {
    if (subjects) subjects->push_back(m.subject);
    if (m.subject.size() < 5 || m.subject.substr(m.subject.size() - 5) != ".body") continue;
    auto f = schema::decode_skeleton_frame(m.payload, m.subject);
    EXPECT_TRUE(f) << f.error().message();
    if (f) out.push_back(*f);
  }
  return out;
}

TEST(BodyCli, OfflineBvhPrintsFramesAndTheGuessedUnits) {
  AVATEER_REQUIRE_DATA(clip, "body/bvh/cmu_131/131_01.bvh");
  ScratchDir dir;
  const auto r = run_program(kBody, {"--bvh", clip.string(), "--offline", "--max-frames", "10"}, dir.path());
  ASSERT_EQ(describe(r), "exited with 0") << r.err;
  EXPECT_EQ(count_lines_starting(r.out, "frame "), 10) << r.out;
  EXPECT_TRUE(has(r.out, "frame 9  t 0.075 s")) << r.out;  // 9 frames at 1/120 s
  EXPECT_TRUE(has(r.out, "frames 10 ")) << r.out;
  EXPECT_TRUE(has(r.err, "guessed CMU unit")) << r.err;
  EXPECT_TRUE(has(r.err, "neck <- lowerneck")) << r.err;
  // --quiet: the summary and the units only.
  const auto q = run_program(kBody, {"--bvh", clip.string(), "--offline", "--max-frames", "10", "--quiet", "--units", "cmu"}, dir.path());
  ASSERT_EQ(describe(q), "exited with 0") << q.err;
  EXPECT_EQ(count_lines_starting(q.out, "frame "), 0);
  EXPECT_TRUE(has(q.err, "given")) << q.err;
}

TEST(BodyCli, RecordsAKinectFileAndReplaysIt) {
  AVATEER_REQUIRE_DATA(csv, "body/kinect/msrc12/P1_1_1_p06.csv");
  ScratchDir dir;
  const fs::path rec = dir / "p1.avrec";
  const auto r = run_program(
      kBody,
      {"--kinect", csv.string(), "--kinect-format", "msrc12", "--offline", "--quiet", "--user", "alice", "--room", "lab", "--record", rec.string()},
      dir.path());
  ASSERT_EQ(describe(r), "exited with 0") << r.err;
  EXPECT_TRUE(has(r.err, "20 untracked rows skipped")) << r.err;
  std::vector<std::string> subjects;
  const auto frames = body_frames(rec, &subjects);
  ASSERT_EQ(frames.size(), 1027u - 20u);  // every tracked row
  ASSERT_FALSE(subjects.empty());
  EXPECT_EQ(subjects.front(), "avateer.lab.alice.announce");  // the recording opens with the announce
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].user, "alice");
    EXPECT_EQ(frames[i].sequence, i);
    if (i > 0) {
      EXPECT_GT(frames[i].capture_time_ns, frames[i - 1].capture_time_ns);
    }
  }
  // The span of the file's timestamps from the first tracked row (row 21) to the last, in usec.
  std::ifstream in(csv);
  std::vector<long long> stamps;
  for (std::string line; std::getline(in, line);) stamps.push_back(std::stoll(line));
  ASSERT_EQ(stamps.size(), 1027u);
  EXPECT_EQ(frames.back().capture_time_ns - frames.front().capture_time_ns, (stamps.back() - stamps[20]) * 1000);

  const auto replay = run_program(kBody, {"--replay", rec.string(), "--offline", "--max-frames", "5"}, dir.path());
  ASSERT_EQ(describe(replay), "exited with 0") << replay.err;
  EXPECT_EQ(count_lines_starting(replay.out, "frame "), 5);
  EXPECT_TRUE(has(replay.err, "1007 body frames of alice")) << replay.err;
}

TEST(BodyCli, MirrorSwapsSidesAndNegatesX) {
  AVATEER_REQUIRE_DATA(clip, "body/bvh/bandai_namco/dataset-1_bye_normal_001.bvh");
  ScratchDir dir;
  for (const std::string name : {"plain", "mirror"}) {
    std::vector<std::string> args = {"--bvh",        clip.string(), "--offline", "--quiet",
                                     "--max-frames", "3",           "--record",  (dir / (name + ".avrec")).string()};
    if (name == "mirror") args.push_back("--mirror");
    const auto r = run_program(kBody, args, dir.path());
    ASSERT_EQ(describe(r), "exited with 0") << r.err;
  }
  const auto plain = body_frames(dir / "plain.avrec"), mirror = body_frames(dir / "mirror.avrec");
  ASSERT_EQ(plain.size(), 3u);
  ASSERT_EQ(mirror.size(), 3u);
  const int ls = static_cast<int>(schema::SkeletonJoint::kLeftShoulder), rs = static_cast<int>(schema::SkeletonJoint::kRightShoulder);
  for (int f = 0; f < 3; ++f) {
    const auto& a = plain[static_cast<std::size_t>(f)].joints;
    const auto& b = mirror[static_cast<std::size_t>(f)].joints;
    EXPECT_FLOAT_EQ(b[ls].position.x(), -a[rs].position.x());
    EXPECT_FLOAT_EQ(b[ls].position.y(), a[rs].position.y());
    EXPECT_FLOAT_EQ(b[0].position.x(), -a[0].position.x());
    ASSERT_TRUE(b[ls].orientation);
    EXPECT_NEAR(b[ls].orientation->determinant(), 1.0f, 1e-4f);
  }
}

TEST(BodyCli, BadInputIsAClearError) {
  ScratchDir dir;
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  std::ofstream(dir / "bad.json") << R"({"torso": "Hips", "neck": 5, "head": true})";
  std::ofstream(dir / "bad.txt") << "1 2 3\n";
  std::ofstream(dir / "tiny.bvh")
      << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
  const Case cases[] = {
      {{"--bvh", (dir / "none.bvh").string(), "--offline"}, (dir / "none.bvh").string()},
      {{"--kinect", (dir / "bad.txt").string(), "--offline"}, "--kinect-format"},
      {{"--kinect", (dir / "bad.txt").string(), "--kinect-format", "kinect2", "--offline"}, "expected msrc12, utkinect or msr3d"},
      {{"--kinect", (dir / "bad.txt").string(), "--kinect-format", "utkinect", "--offline"}, (dir / "bad.txt").string() + ": line 1"},
      {{"--bvh", (dir / "tiny.bvh").string(), "--offline"}, "joint \"neck\""},
      {{"--bvh", (dir / "tiny.bvh").string(), "--units", "furlong", "--offline"}, "expected m, cm, mm, inch or cmu"},
      {{"--bvh", (dir / "tiny.bvh").string(), "--joint-map", (dir / "bad.json").string(), "--offline"}, "bad.json: head: expected a joint name"},
      {{"--bvh", (dir / "tiny.bvh").string()}, "--user/--room"},
      {{"--kinect", (dir / "bad.txt").string(), "--kinect-format", "utkinect", "--units", "cm", "--offline"}, "--units: only for bvh sources"},
      {{"--openni", "--offline"}, "NiTE2 not installed (it is not in Debian)"},
      {{"--replay", (dir / "none.avrec").string(), "--offline"}, "none.avrec"},
  };
  for (const Case& c : cases) {
    const auto r = run_program(kBody, c.args, dir.path());
    ASSERT_TRUE(r.exited) << describe(r);
    EXPECT_EQ(r.status, 1) << c.args[0] << " " << c.args[1] << ": " << r.err;
    EXPECT_TRUE(has(r.err, c.says)) << "expected \"" << c.says << "\" in: " << r.err;
  }
  // Two sources, or none: the command line is refused.
  const auto two = run_program(kBody, {"--bvh", "a.bvh", "--openni", "--offline"}, dir.path());
  ASSERT_TRUE(two.exited);
  EXPECT_NE(two.status, 0);
  const auto none = run_program(kBody, {"--offline"}, dir.path());
  ASSERT_TRUE(none.exited);
  EXPECT_NE(none.status, 0);
}

#else  // AVATEER_BODY_NET_TESTS

using namespace std::chrono_literals;

struct Received {
  std::mutex m;
  std::vector<schema::SkeletonFrame> frames;
  std::vector<schema::ChannelAnnounce> announces;
};

void subscribe(net::Client& c, Received& got, std::optional<net::Subscription>& bodies, std::optional<net::Subscription>& announces) {
  const net::ChannelFilter filter{"lab", {"alice"}};
  auto b = c.subscribe_body(filter, [&](const net::Channel&, schema::SkeletonFrame f) {
    std::lock_guard lock(got.m);
    got.frames.push_back(std::move(f));
  });
  auto a = c.subscribe_announce(filter, [&](const net::Channel&, schema::ChannelAnnounce x) {
    std::lock_guard lock(got.m);
    got.announces.push_back(std::move(x));
  });
  ASSERT_TRUE(b && a);
  bodies.emplace(std::move(b).value());
  announces.emplace(std::move(a).value());
  ASSERT_TRUE(c.flush(2s));
}

TEST(BodyCliNet, PublishesInRealTimeToTheServerGiven) {
  AVATEER_REQUIRE_DATA(clip, "body/bvh/bandai_namco/dataset-1_walk_normal_001.bvh");
  ScratchDir dir;
  auto server = net::LocalServer::start(net::testing::server_options());
  ASSERT_TRUE(server) << server.error().message();
  auto client = net::Client::connect(server->url());
  ASSERT_TRUE(client) << client.error().message();
  Received got;
  std::optional<net::Subscription> bodies, announces;
  subscribe(*client, got, bodies, announces);

  const auto t0 = std::chrono::steady_clock::now();
  const auto r =
      run_program(kBody, {"--bvh", clip.string(), "--user", "alice", "--room", "lab", "--nats", server->url(), "--max-frames", "30"}, dir.path());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(describe(r), "exited with 0") << r.err;
  EXPECT_TRUE(has(r.out, "frames 30 ")) << r.out;
  EXPECT_TRUE(has(r.out, "0 refused")) << r.out;
  EXPECT_GE(seconds, 29.0 / 30.0);  // paced: frame 29 leaves 0.967 s after frame 0
  ASSERT_TRUE(net::testing::wait_until(
      [&] {
        std::lock_guard lock(got.m);
        return got.frames.size() >= 30 && !got.announces.empty();
      },
      5s));
  std::lock_guard lock(got.m);
  ASSERT_EQ(got.frames.size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) {
    EXPECT_EQ(got.frames[i].sequence, i);
    EXPECT_EQ(got.frames[i].user, "alice");
    if (i > 0) {
      EXPECT_NEAR((got.frames[i].capture_time_ns - got.frames[i - 1].capture_time_ns) * 1e-9, 1.0 / 30, 1e-6);
    }
  }
  EXPECT_EQ(got.announces.front().room, "lab");
  ASSERT_EQ(got.announces.front().streams.size(), 1u);
  EXPECT_EQ(got.announces.front().streams[0], schema::StreamKind::kBody);
}

TEST(BodyCliNet, JoinsTheSharedServerWithoutNats) {
  AVATEER_REQUIRE_DATA(csv, "body/kinect/utkinect/joints_s01_e01.txt");
  ScratchDir dir;
  const fs::path run = dir / "xdg";
  fs::create_directories(run);
  ::setenv("XDG_RUNTIME_DIR", run.c_str(), 1);  // this test's own shared server
  net::SharedServerOptions so;
  so.server = net::testing::server_options();
  auto shared = net::SharedServer::join(so);
  ASSERT_TRUE(shared) << shared.error().message();
  auto client = net::Client::connect(shared->url());
  ASSERT_TRUE(client);
  Received got;
  std::optional<net::Subscription> bodies, announces;
  subscribe(*client, got, bodies, announces);
  const auto r = run_program(
      kBody, {"--kinect", csv.string(), "--kinect-format", "utkinect", "--user", "alice", "--room", "lab", "--max-frames", "10"}, dir.path());
  ASSERT_EQ(describe(r), "exited with 0") << r.err;
  EXPECT_TRUE(has(r.err, shared->url())) << r.err;  // "publishing on ... via <the shared server>"
  ASSERT_TRUE(net::testing::wait_until(
      [&] {
        std::lock_guard lock(got.m);
        return got.frames.size() >= 10;
      },
      5s));
  std::lock_guard lock(got.m);
  EXPECT_EQ(got.frames.size(), 10u);
}

#endif

}  // namespace
}  // namespace avateer
