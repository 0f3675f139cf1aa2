// The body capturer's sending side (label net): BodyPublisher on a private nats-server sends every
// frame with no gaps, stamped with this machine's clock, announces the body stream and offers the
// avatar and its bone map as assets a renderer fetches byte for byte; the recording holds the
// announce and the same bytes; offline, nothing is sent and the recording still fills.
#include "avateer/room/body_publisher.h"

#include <gtest/gtest.h>

#include <fstream>
#include <mutex>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/data_schema/recording.h"
#include "avateer/net/assets.h"
#include "avateer/net/client.h"
#include "avateer/net/stream_stats.h"
#include "net_test_support.h"
#include "testing.h"

namespace avateer::room {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<schema::SkeletonFrame> walk(int n) {
  auto src = avatar::synthetic_walk_source({.seconds = 1});
  EXPECT_TRUE(src) << src.error().message();
  std::vector<schema::SkeletonFrame> frames;
  for (int i = 0; i < n; ++i) frames.push_back(**(*src)->next());
  return frames;
}

TEST(BodyPublisher, EveryFrameArrivesStampedAndTheAvatarIsOffered) {
  avateer::testing::ScratchDir dir;
  { std::ofstream(dir / "Fox.glb", std::ios::binary) << "glTF-bytes-of-a-fox"; }
  { std::ofstream(dir / "fox-map.json") << R"({"torso": "Hips"})"; }
  auto server = net::LocalServer::start(net::testing::server_options());
  ASSERT_TRUE(server) << server.error().message();
  auto pub_client = net::Client::connect(server->url());
  auto sub_client = net::Client::connect(server->url());
  ASSERT_TRUE(pub_client && sub_client);
  std::mutex m;
  std::vector<schema::SkeletonFrame> got;
  std::optional<schema::ChannelAnnounce> announce;
  const net::ChannelFilter filter{"lab", {"bob"}};
  auto bs = sub_client->subscribe_body(filter, [&](const net::Channel&, schema::SkeletonFrame f) {
    std::lock_guard lock(m);
    got.push_back(std::move(f));
  });
  auto as = sub_client->subscribe_announce(filter, [&](const net::Channel&, schema::ChannelAnnounce a) {
    std::lock_guard lock(m);
    announce = std::move(a);
  });
  ASSERT_TRUE(bs && as);
  ASSERT_TRUE(sub_client->flush(2s));

  BodyPublisherOptions o{.user = "bob", .room = "lab", .avatar = dir / "Fox.glb", .bone_map = dir / "fox-map.json", .record = dir / "bob.avrec"};
  auto pub = BodyPublisher::start(&*pub_client, o);
  ASSERT_TRUE(pub) << pub.error().message();
  EXPECT_EQ(pub->subject(), "avateer.lab.bob.body");
  const std::vector<schema::SkeletonFrame> frames = walk(20);
  for (const auto& f : frames) ASSERT_TRUE(pub->publish(f, f.capture_time_ns));
  auto stats = pub->finish();
  ASSERT_TRUE(stats) << stats.error().message();
  EXPECT_EQ(stats->frames, 20u);
  EXPECT_EQ(stats->recorded, 23u);  // the announce, one chunk per asset, then every frame
  ASSERT_TRUE(net::testing::wait_until([&] {
    std::lock_guard lock(m);
    return got.size() == frames.size() && announce.has_value();
  }));
  std::lock_guard lock(m);
  ASSERT_EQ(got.size(), frames.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].user, "bob");
    EXPECT_EQ(got[i].sequence, i);  // no gaps, from 0
    // This machine's monotonic clock: the publisher's start plus the clip's time.
    EXPECT_EQ(got[i].capture_time_ns, pub->start_ns() + frames[i].capture_time_ns);
    EXPECT_EQ(got[i].media_time_ns, frames[i].capture_time_ns);  // the clip's own time beside it
    EXPECT_EQ(got[i].joints[3].position, frames[i].joints[3].position);
  }
  ASSERT_TRUE(announce);
  EXPECT_EQ(announce->streams, std::vector<schema::StreamKind>{schema::StreamKind::kBody});
  EXPECT_EQ(announce->avatar_id, "Fox.glb");
  ASSERT_EQ(announce->assets.size(), 2u);
  EXPECT_EQ(announce->assets[0].kind, "avatar");
  EXPECT_EQ(announce->assets[1].kind, "bone-map");
  EXPECT_EQ(announce->assets[1].id, "Fox.bone-map.json");
  const std::string want[] = {contents(dir / "Fox.glb"), contents(dir / "fox-map.json")};
  for (int k = 0; k < 2; ++k) {
    auto bytes = net::fetch_asset(*sub_client, "lab", "bob", announce->assets[k], 10s);
    ASSERT_TRUE(bytes) << bytes.error().message();
    EXPECT_EQ(std::string(bytes->begin(), bytes->end()), want[k]);
  }
  // The recording: the announce (with its assets), each asset as its one reply chunk, then the
  // frames' exact bytes.
  auto rec = schema::read_recording(dir / "bob.avrec");
  ASSERT_TRUE(rec) << rec.error().message();
  ASSERT_EQ(rec->messages.size(), 23u);
  EXPECT_EQ(rec->messages[0].subject, "avateer.lab.bob.announce");
  auto recorded_announce = schema::decode_channel_announce(rec->messages[0].payload, "rec");
  ASSERT_TRUE(recorded_announce);
  EXPECT_EQ(recorded_announce->assets, announce->assets);
  EXPECT_EQ(rec->messages[1].subject, "avateer.lab.bob._asset.Fox.glb");
  EXPECT_EQ(rec->messages[2].subject, "avateer.lab.bob._asset.Fox.bone-map.json");
  for (int k = 0; k < 2; ++k) {
    net::AssetJoiner joiner("rec");
    auto reply = net::parse_asset_reply(rec->messages[1 + k].payload, "rec");
    ASSERT_TRUE(reply) << reply.error().message();
    ASSERT_TRUE(joiner.add(*reply)) << k;
    ASSERT_TRUE(joiner.complete());
    auto joined = std::move(joiner).finish(announce->assets[k]);
    ASSERT_TRUE(joined) << joined.error().message();
    EXPECT_EQ(std::string(joined->begin(), joined->end()), want[k]);
  }
  for (std::size_t i = 3; i < rec->messages.size(); ++i) {
    EXPECT_EQ(rec->messages[i].subject, "avateer.lab.bob.body");
    auto f = schema::decode_skeleton_frame(rec->messages[i].payload, "rec");
    ASSERT_TRUE(f) << f.error().message();
    EXPECT_EQ(f->sequence, i - 3);
  }
}

TEST(BodyPublisher, OfflineSendsNothingAndRecordsAtMediaTimes) {
  avateer::testing::ScratchDir dir;
  auto pub = BodyPublisher::start(nullptr, {.user = "bob", .room = "lab", .record = dir / "off.avrec"});
  ASSERT_TRUE(pub) << pub.error().message();
  const std::vector<schema::SkeletonFrame> frames = walk(5);
  for (const auto& f : frames) ASSERT_TRUE(pub->publish(f, f.capture_time_ns));
  ASSERT_TRUE(pub->finish());
  auto rec = schema::read_recording(dir / "off.avrec");
  ASSERT_TRUE(rec) << rec.error().message();
  ASSERT_EQ(rec->messages.size(), 6u);
  for (std::size_t i = 1; i < rec->messages.size(); ++i) EXPECT_EQ(rec->messages[i].time_offset_ns, frames[i - 1].capture_time_ns);
}

TEST(BodyPublisher, ALiveSourceSendsNoMediaTime) {
  avateer::testing::ScratchDir dir;
  auto pub = BodyPublisher::start(nullptr, {.user = "bob", .room = "lab", .record = dir / "live.avrec", .live = true});
  ASSERT_TRUE(pub) << pub.error().message();
  ASSERT_TRUE(pub->publish(walk(1)[0], 5'000'000));
  ASSERT_TRUE(pub->finish());
  auto rec = schema::read_recording(dir / "live.avrec");
  ASSERT_TRUE(rec) << rec.error().message();
  auto f = schema::decode_skeleton_frame(rec->messages.at(1).payload, "rec");
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_FALSE(f->media_time_ns);
  EXPECT_EQ(f->capture_time_ns, pub->start_ns() + 5'000'000);
}

TEST(BodyPublisher, RefusesABoneMapWithoutAvatarAndNamesAMissingFile) {
  auto lone = BodyPublisher::start(nullptr, {.user = "bob", .room = "lab", .bone_map = "map.json"});
  ASSERT_FALSE(lone);
  EXPECT_EQ(lone.error().field(), "bone_map");
  auto missing = BodyPublisher::start(nullptr, {.user = "bob", .room = "lab", .avatar = "/nonexistent/Fox.glb"});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("/nonexistent/Fox.glb"), std::string::npos) << missing.error().message();
  auto bad_room = BodyPublisher::start(nullptr, {.user = "bob", .room = "no.dots"});
  EXPECT_FALSE(bad_room);
}

}  // namespace
}  // namespace avateer::room
