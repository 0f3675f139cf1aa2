// The room renderer without the CLI (label net): on a private nats-server, users join on their
// announce or first frame, get their frames, leave on presence's leave or time out, and the
// avatar and bone map an announce offers are fetched into the cache and used; a file source's
// faces show a real latency on the HUD. (Asset ids that are no file name, "..", "a/b", cannot
// reach it: the announce's decoder refuses them, tests/data-schema/wire_test.cpp.)
#include "avateer/room/room_view.h"

#include <gtest/gtest.h>

#include <fstream>
#include <mutex>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/avatar_runtime/hud.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/net/client.h"
#include "avateer/net/stream_stats.h"
#include "avateer/room/body_publisher.h"
#include "avateer/tracker/face_publisher.h"
#include "net_test_support.h"
#include "testing.h"

namespace avateer::room {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct Room {
  std::optional<net::LocalServer> server;
  std::optional<net::Client> pub, sub;
  std::mutex mu;
  std::vector<std::string> said;
  void connect() {
    auto s = net::LocalServer::start(net::testing::server_options());
    ASSERT_TRUE(s) << s.error().message();
    server.emplace(std::move(s).value());
    auto p = net::Client::connect(server->url());
    auto c = net::Client::connect(server->url());
    ASSERT_TRUE(p && c);
    pub.emplace(std::move(p).value());
    sub.emplace(std::move(c).value());
  }
  RoomViewOptions options(const fs::path& cache) {
    RoomViewOptions o;
    o.room = "lab";
    o.asset_cache = cache;
    o.on_message = [this](const std::string& line) {
      std::lock_guard lock(mu);
      said.push_back(line);
    };
    return o;
  }
  bool heard(const std::string& part) {
    std::lock_guard lock(mu);
    for (const auto& l : said) {
      if (l.find(part) != std::string::npos) return true;
    }
    return false;
  }
};

schema::SkeletonFrame walk_frame() {
  auto src = avatar::synthetic_walk_source({.seconds = 1});
  return **(*src)->next();
}

// Steps the view (at `now`) until `done` holds, for up to 10 s.
template <class Pred>
bool step_until(RoomView& view, Pred done, double now = 0) {
  return net::testing::wait_until(
      [&] {
        view.step(now);
        return done();
      },
      10000ms);
}

TEST(RoomView, AnAnnouncedUserJoinsGetsItsFramesAndLeaves) {
  Room r;
  ASSERT_NO_FATAL_FAILURE(r.connect());
  avateer::testing::ScratchDir dir;
  auto view = RoomView::start(*r.sub, r.options(dir / "cache"));
  ASSERT_TRUE(view) << view.error().message();
  auto pub = std::make_optional(BodyPublisher::start(&*r.pub, {.user = "bob", .room = "lab"}).value());
  ASSERT_TRUE(step_until(*view, [&] { return view->scene().has_user("bob"); }));
  EXPECT_TRUE(r.heard("joined bob (capsule-man)"));  // no avatar offered, no default: the capsule man
  const schema::SkeletonFrame f = walk_frame();
  ASSERT_TRUE(pub->publish(f, 0));
  ASSERT_TRUE(r.pub->flush(2s));
  ASSERT_TRUE(step_until(*view, [&] { return view->scene().user("bob")->skeleton.has_value(); }));
  EXPECT_EQ(view->scene().user("bob")->skeleton->joints[0].position, f.joints[0].position);
  EXPECT_TRUE(view->scene().user("bob")->retargeted.has_value());
  pub.reset();  // the announcer stops: presence's leave after its gone_after
  ASSERT_TRUE(step_until(*view, [&] { return !view->scene().has_user("bob"); }));
  EXPECT_TRUE(r.heard("removed bob (left)"));
}

TEST(RoomView, AUserWithoutAnnounceJoinsOnItsFirstFrameAndTimesOut) {
  Room r;
  ASSERT_NO_FATAL_FAILURE(r.connect());
  avateer::testing::ScratchDir dir;
  RoomViewOptions o = r.options(dir / "cache");
  o.user_timeout_s = 2;
  auto view = RoomView::start(*r.sub, o);
  ASSERT_TRUE(view) << view.error().message();
  ASSERT_TRUE(r.sub->flush(2s));  // the subscriptions are on the server before the one frame
  auto pub = BodyPublisher::start(&*r.pub, {.user = "eve", .room = "lab", .announce = false});
  ASSERT_TRUE(pub) << pub.error().message();
  ASSERT_TRUE(pub->publish(walk_frame(), 0));
  ASSERT_TRUE(r.pub->flush(2s));
  ASSERT_TRUE(step_until(
      *view, [&] { return view->scene().has_user("eve"); }, 10.0));
  view->step(11.9);  // within the timeout of the last message (at 10 s)
  EXPECT_TRUE(view->scene().has_user("eve"));
  view->step(12.1);
  EXPECT_FALSE(view->scene().has_user("eve"));
  EXPECT_TRUE(r.heard("removed eve (timed out)"));
}

TEST(RoomView, TheAnnouncedAvatarAndBoneMapAreFetchedAndUsed) {
  AVATEER_REQUIRE_DATA(avatar_file, "avatars/CesiumMan.glb");
  const fs::path map = avateer::testing::source_root() / "bone-maps" / "CesiumMan.json";
  Room r;
  ASSERT_NO_FATAL_FAILURE(r.connect());
  avateer::testing::ScratchDir dir;
  auto view = RoomView::start(*r.sub, r.options(dir / "cache"));
  ASSERT_TRUE(view) << view.error().message();
  auto pub = BodyPublisher::start(&*r.pub, {.user = "bob", .room = "lab", .avatar = avatar_file, .bone_map = map});
  ASSERT_TRUE(pub) << pub.error().message();
  ASSERT_TRUE(step_until(*view, [&] { return view->scene().has_user("bob"); }));
  const std::string source = view->scene().user("bob")->avatar->source;
  EXPECT_EQ(fs::path(source).filename(), "CesiumMan.glb");
  EXPECT_EQ(fs::path(source).parent_path().parent_path(), dir / "cache") << source;  // fetched, not the original
  EXPECT_EQ(fs::file_size(source), fs::file_size(avatar_file));
  EXPECT_TRUE(fs::is_regular_file(fs::path(source).parent_path() / "CesiumMan.bone-map.json"));
  // Loaded with the fetched bone map: what the original file gives with the repository's map.
  avatar::AvatarLibrary direct;
  EXPECT_EQ(view->scene().user("bob")->avatar->unmapped, direct.load(avatar_file, {.bone_map = map}).value()->unmapped);
  EXPECT_TRUE(r.heard("joined bob (" + source + ")"));
}

}  // namespace
}  // namespace avateer::room

namespace avateer::room {
namespace {

// Faces from a file source (a video's frames, times from 0) published at their own pace: sent as
// the publisher's start + media time (face_publisher.h), the room's HUD shows a real latency
// (no more than the run itself took, against the hours a bare media time gives on a monotonic
// clock); stamped with the bare media time, as before, it shows none (unknown).
TEST(RoomView, AFileSourcesFaceShowsARealLatencyOnTheHud) {
  Room r;
  ASSERT_NO_FATAL_FAILURE(r.connect());
  avateer::testing::ScratchDir dir;
  auto view = RoomView::start(*r.sub, r.options(dir / "cache"));
  ASSERT_TRUE(view) << view.error().message();
  ASSERT_TRUE(r.sub->flush(2s));
  const face::FaceTemplate tmpl = face::generate_default_template();
  auto media = tracker::FacePublisher::start(&*r.pub, tmpl, {.user = "vid", .room = "lab", .texture_hz = 0, .media_times = true});
  auto bare = tracker::FacePublisher::start(&*r.pub, tmpl, {.user = "old", .room = "lab", .texture_hz = 0});
  ASSERT_TRUE(media && bare);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 25; ++i) {
    tracker::TrackedFace f;
    f.index = i;
    f.capture_time_ns = i * 40'000'000LL;  // 25 fps, from 0
    f.width = 320;
    f.height = 240;
    std::this_thread::sleep_until(start + std::chrono::nanoseconds(f.capture_time_ns));
    ASSERT_TRUE(media->publish(f, cv::Mat()));
    ASSERT_TRUE(bare->publish(f, cv::Mat()));
    view->step(1e-9 * static_cast<double>(f.capture_time_ns));
  }
  ASSERT_TRUE(r.pub->flush(2s));
  ASSERT_TRUE(step_until(
      *view, [&] { return view->scene().has_user("vid") && view->scene().has_user("old"); }, 1.0));
  std::this_thread::sleep_for(300ms);  // the last frames delivered
  view->step(2.0);                     // past the statistics' half-second period
  const auto vid = view->scene().user("vid")->stats.face, old = view->scene().user("old")->stats.face;
  ASSERT_TRUE(vid.latency_ms) << "a file source's latency is known";
  EXPECT_GE(*vid.latency_ms, 0.0);
  // Not above the time the whole publishing took: a frame's latency is within the run.
  const double run_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(*vid.latency_ms, run_ms);
  EXPECT_FALSE(old.latency_ms) << "bare media times are on no clock of this machine";
  bool shown = false;
  for (const std::string& line : avatar::hud_lines(view->scene().hud_entries(2.0))) shown |= line.find(" ms ") != std::string::npos;
  EXPECT_TRUE(shown) << "the HUD prints the latency";
}

}  // namespace
}  // namespace avateer::room
