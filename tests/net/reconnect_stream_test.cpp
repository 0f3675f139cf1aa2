// kill -9 of the server in the middle of a stream (net label): with the default reconnect options
// both clients are back within 2 s of the restart, the stream carries on, the gap shows as lost
// frames, and nothing crashes.
#include <gtest/gtest.h>

#include <atomic>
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
using Clock = std::chrono::steady_clock;

TEST(ReconnectMidStream, ClientsAreBackWithinTwoSecondsAndTheStreamGoesOn) {
  auto server = LocalServer::start(avateer::net::testing::server_options());
  ASSERT_TRUE(server) << server.error().message();
  std::atomic<int> reconnected{0};
  std::mutex mu;
  std::vector<Clock::time_point> back_at;
  ClientOptions o;  // the default reconnect options: 100 ms doubling to 5 s, 100 ms jitter
  o.on_event = [&](const ConnectionEvent& e) {
    if (e.kind != ConnectionEventKind::kReconnected) return;
    std::lock_guard<std::mutex> lock(mu);
    back_at.push_back(Clock::now());
    reconnected.fetch_add(1);
  };
  auto pub = Client::connect(server->url(), o);
  auto sub = Client::connect(server->url(), o);
  ASSERT_TRUE(pub && sub);
  std::atomic<std::uint64_t> received{0}, first_seq{0}, last_seq{0};
  auto s = sub->subscribe_body({"live"}, [&](const Channel&, schema::SkeletonFrame f) {
    if (received.fetch_add(1) == 0) first_seq.store(f.sequence);
    last_seq.store(f.sequence);
  });
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_TRUE(sub->flush(2000ms));

  // 100 Hz from a thread of its own; publishes while disconnected go to libnats's buffer or fail.
  std::atomic<bool> run{true};
  std::atomic<std::uint64_t> sent{0}, failed{0};
  std::jthread publisher([&] {
    std::uint64_t seq = 0;
    auto next = Clock::now();
    while (run.load()) {
      std::this_thread::sleep_until(next += 10ms);
      if (pub->publish_body("live", avateer::net::testing::test_skeleton("alice", ++seq))) {
        sent.fetch_add(1);
      } else {
        failed.fetch_add(1);
      }
    }
  });
  ASSERT_TRUE(avateer::net::testing::wait_until([&] { return received.load() > 50; }, 5000ms));

  server->kill();  // kill -9, mid-stream
  std::this_thread::sleep_for(300ms);
  const std::uint64_t before = received.load();
  ASSERT_TRUE(server->restart()) << server->read_log().value();
  const Clock::time_point restarted = Clock::now();
  ASSERT_TRUE(avateer::net::testing::wait_until([&] { return reconnected.load() >= 2; }, 5000ms)) << "not both clients reconnected";
  double worst = 0;
  {
    std::lock_guard<std::mutex> lock(mu);
    for (auto t : back_at) worst = std::max(worst, std::chrono::duration<double>(t - restarted).count());
  }
  std::printf("reconnected %.3f s after the restart (both clients)\n", worst);
  EXPECT_LE(worst, 2.0);
  // The stream carries on: new frames, with sequence numbers from after the crash.
  ASSERT_TRUE(avateer::net::testing::wait_until([&] { return received.load() > before + 50; }, 5000ms));
  run = false;
  publisher.join();
  ASSERT_TRUE(pub->flush(2000ms));
  std::this_thread::sleep_for(300ms);  // the last frames reach the callback
  EXPECT_GT(last_seq.load(), 100u);
  const SubscriptionStats st = s->stats();
  std::printf("sent %llu, failed %llu, received %llu, lost (gaps) %llu\n", static_cast<unsigned long long>(sent.load()),
              static_cast<unsigned long long>(failed.load()), static_cast<unsigned long long>(st.delivered),
              static_cast<unsigned long long>(st.lost));
  EXPECT_EQ(st.malformed, 0u);
  // Every frame from the first to the last seen is either delivered or counted lost.
  EXPECT_EQ(st.sequence_resets, 0u);
  EXPECT_EQ(st.delivered + st.lost, last_seq.load() - first_seq.load() + 1);
}

}  // namespace
