// Per-channel statistics kept by typed subscriptions (SubscribeOptions::channel_stats), against a
// real nats-server: frames, losses and latency of each user's channel.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "avateer/net/client.h"
#include "avateer/net/server.h"
#include "net_test_support.h"
#include "test_frames.h"

namespace {

using namespace avateer;
using namespace avateer::net;
using namespace std::chrono_literals;

constexpr std::int64_t kAliceAgeNs = 60'000'000'000;

TEST(ChannelStats, TypedSubscriptionsCountEachChannel) {
  auto server = LocalServer::start(avateer::net::testing::server_options());
  ASSERT_TRUE(server) << server.error().message();
  auto pub = Client::connect(server->url());
  auto sub = Client::connect(server->url());
  ASSERT_TRUE(pub && sub);
  SubscribeOptions o;
  o.channel_stats = std::make_shared<StreamStats>();
  std::atomic<int> got{0};
  auto s = sub->subscribe_body(
      {"lab"}, [&](const Channel&, schema::SkeletonFrame) { got.fetch_add(1); }, o);
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_TRUE(sub->flush(2000ms));
  // alice: 60 frames with 10 never sent (a gap), each stamped as captured 60 s before it is
  // published; bob: 20 frames stamped when published. Latency = receive - capture, so alice's is
  // at least 60 s and bob's below it (every frame arrives within the waits below, far under 60 s):
  // behaviour, not speed (delivery times are measured in bench/).
  int sent = 0;
  for (std::uint64_t seq = 1; seq <= 60; ++seq) {
    if (seq > 20 && seq <= 30) continue;
    auto f = avateer::net::testing::test_skeleton("alice", seq);
    f.capture_time_ns = monotonic_ns() - kAliceAgeNs;
    ASSERT_TRUE(pub->publish_body("lab", f));
    ++sent;
    if (seq <= 20) {
      auto b = avateer::net::testing::test_skeleton("bob", seq);
      b.capture_time_ns = monotonic_ns();
      ASSERT_TRUE(pub->publish_body("lab", b));
      ++sent;
    }
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_TRUE(pub->flush(2000ms));
  ASSERT_TRUE(avateer::net::testing::wait_until([&] { return got.load() == sent; }, 5000ms));
  const auto snap = o.channel_stats->snapshot();
  ASSERT_EQ(snap.size(), 2u);
  EXPECT_EQ(snap[0].channel.user, "alice");
  EXPECT_EQ(snap[0].frames, 50u);
  EXPECT_EQ(snap[0].lost, 10u);
  EXPECT_GE(snap[0].latency.p50_ms, kAliceAgeNs * 1e-6);
  EXPECT_GT(snap[0].rate_hz, 0.0);
  EXPECT_EQ(snap[1].channel.user, "bob");
  EXPECT_EQ(snap[1].frames, 20u);
  EXPECT_EQ(snap[1].lost, 0u);
  EXPECT_GE(snap[1].latency.p50_ms, 0.0);
  EXPECT_LT(snap[1].latency.p50_ms, snap[0].latency.p50_ms);  // fresh frames, against alice's stamped-old ones
  EXPECT_GT(snap[1].bytes, 0u);
}

}  // namespace
