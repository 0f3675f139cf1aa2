// bench_net's fan-out half (net_bench_fanout.cpp), called from net_bench.cpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avateer/data_schema/wire.h"
#include "avateer/net/stream_stats.h"

struct FanoutResult {
  std::uint64_t expected = 0, received = 0, lost = 0, skipped = 0;
  avateer::net::LatencySummary latency;
};

inline constexpr int kFanoutChannels = 100, kFanoutHz = 30, kFanoutSubscribers = 10, kFanoutPublishers = 10;

FanoutResult fanout_ours(const std::string& url, const avateer::schema::FaceFrame& frame, double seconds);
FanoutResult fanout_raw(const std::string& url, const std::vector<std::uint8_t>& encoded, double seconds);
