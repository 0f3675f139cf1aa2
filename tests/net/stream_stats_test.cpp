// StreamStats and LatestWins (net/stream_stats.h): loss, reordering, resets, skips, rate and
// latency percentiles from hand-made sequences, no network.
#include <gtest/gtest.h>

#include <thread>

#include "avateer/net/stream_stats.h"

namespace {

using avateer::net::Channel;
using avateer::net::LatestWins;
using avateer::net::Stream;
using avateer::net::StreamStats;

const Channel kAlice{"lab", "alice", Stream::kFace};
const Channel kBob{"lab", "bob", Stream::kBody};
constexpr std::int64_t kMs = 1'000'000;

TEST(StreamStats, CountsLossReorderingAndResetsApart) {
  StreamStats s;
  std::int64_t t = 0;
  for (std::uint64_t seq : {1, 2, 3, 6, 7, 5, 8, 9, 2000, 2001, 3}) {
    s.on_frame(kAlice, seq, t, t + 10 * kMs, 100);
    t += 10 * kMs;
  }
  const auto snap = s.snapshot();
  ASSERT_EQ(snap.size(), 1u);
  EXPECT_EQ(snap[0].frames, 11u);
  EXPECT_EQ(snap[0].bytes, 1100u);
  // 4 and 5 went missing after 3; 5 arrived late (reordered, no longer lost); 10..1999 lost; then
  // 3 after 2001 is a restart.
  EXPECT_EQ(snap[0].reordered, 1u);
  EXPECT_EQ(snap[0].lost, 1u + 1990u);
  EXPECT_EQ(snap[0].resets, 1u);
}

TEST(StreamStats, LatencyPercentilesAndRate) {
  StreamStats s;
  // 100 frames at 100 Hz with latencies 1..100 ms.
  for (int i = 0; i < 100; ++i) {
    const std::int64_t receive = i * 10 * kMs;
    s.on_frame(kBob, static_cast<std::uint64_t>(i + 1), receive - (i + 1) * kMs, receive, 10);
  }
  const auto snap = s.snapshot();
  ASSERT_EQ(snap.size(), 1u);
  EXPECT_EQ(snap[0].latency.samples, 100u);
  EXPECT_DOUBLE_EQ(snap[0].latency.p50_ms, 50);
  EXPECT_DOUBLE_EQ(snap[0].latency.p90_ms, 90);
  EXPECT_DOUBLE_EQ(snap[0].latency.p99_ms, 99);
  EXPECT_DOUBLE_EQ(snap[0].latency.max_ms, 100);
  EXPECT_NEAR(snap[0].latency.mean_ms, 50.5, 1e-9);
  EXPECT_NEAR(snap[0].rate_hz, 100, 1e-6);  // the last 2 s hold every frame: 99 gaps over 0.99 s
  EXPECT_EQ(snap[0].lost, 0u);
}

TEST(StreamStats, TotalOverChannelsAndSkips) {
  StreamStats s;
  s.on_frame(kAlice, 1, 0, 2 * kMs, 5);
  s.on_frame(kBob, 1, 0, 4 * kMs, 7);
  s.on_skip(kAlice, 3);
  const auto t = s.total();
  EXPECT_EQ(t.frames, 2u);
  EXPECT_EQ(t.bytes, 12u);
  EXPECT_EQ(t.skipped, 3u);
  EXPECT_DOUBLE_EQ(t.latency.max_ms, 4);
  EXPECT_EQ(s.snapshot().size(), 2u);
  s.clear();
  EXPECT_TRUE(s.snapshot().empty());
}

TEST(LatestWins, KeepsTheNewestAndCountsSkips) {
  LatestWins<int> box;
  EXPECT_FALSE(box.put(kAlice, 1));
  EXPECT_TRUE(box.put(kAlice, 2));  // 1 was never taken: a skip
  EXPECT_FALSE(box.put(kBob, 10));
  auto got = box.take_all();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].first, kAlice);
  EXPECT_EQ(got[0].second, 2);
  EXPECT_EQ(got[1].second, 10);
  EXPECT_TRUE(box.take_all().empty());
  EXPECT_FALSE(box.put(kAlice, 3));  // taken before: not a skip
  EXPECT_EQ(box.skipped(), 1u);
}

TEST(LatestWins, ConcurrentPutAndTakeLoseNothingButSkips) {
  LatestWins<std::uint64_t> box;
  constexpr std::uint64_t kN = 20000;
  std::uint64_t taken = 0, last = 0;
  bool ordered = true;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kN; ++i) box.put(kAlice, i);
  });
  while (last < kN) {
    for (auto& [ch, v] : box.take_all()) {
      ordered = ordered && v > last;
      last = v;
      ++taken;
    }
  }
  producer.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(taken + box.skipped(), kN);  // every frame was either taken or skipped
}

TEST(Clocks, OffsetJoinsTheTwoClocks) {
  const std::int64_t offset = avateer::net::wall_clock_offset_ns();
  EXPECT_NEAR(static_cast<double>(avateer::net::monotonic_ns() + offset), static_cast<double>(avateer::net::wall_clock_ns()), 5e6);
}

}  // namespace
