// StreamStats and the clocks (stream_stats.h).
#include "avateer/net/stream_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace avateer::net {
namespace {

std::int64_t ns_of(std::chrono::nanoseconds d) { return static_cast<std::int64_t>(d.count()); }

}  // namespace

std::int64_t wall_clock_ns() { return ns_of(std::chrono::system_clock::now().time_since_epoch()); }
std::int64_t monotonic_ns() { return ns_of(std::chrono::steady_clock::now().time_since_epoch()); }
std::int64_t wall_clock_offset_ns() { return wall_clock_ns() - monotonic_ns(); }

LatencySummary summarize_latencies(std::vector<double> v) {
  LatencySummary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.samples = v.size();
  s.mean_ms = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  // Nearest rank: the smallest sample with at least p of the samples at or below it.
  auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::clamp<std::size_t>(k, 1, v.size()) - 1];
  };
  s.p50_ms = rank(0.50);
  s.p90_ms = rank(0.90);
  s.p99_ms = rank(0.99);
  s.max_ms = v.back();
  return s;
}

StreamStats::StreamStats(const StreamStatsOptions& options) : options_(options) {
  options_.latency_window = std::max<std::size_t>(options_.latency_window, 1);
}

void StreamStats::on_frame(const Channel& channel, std::uint64_t sequence, std::int64_t capture_wall_ns, std::int64_t receive_wall_ns,
                           std::size_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto key = std::make_tuple(channel.room, channel.user, static_cast<int>(channel.stream));
  auto found = channels_.find(key);
  if (found == channels_.end()) {
    if (channels_.size() >= kMaxStatsChannels) return;  // a publisher inventing names cannot grow this
    found = channels_.try_emplace(key).first;
  }
  PerChannel& p = found->second;
  p.stats.channel = channel;
  ++p.stats.frames;
  p.stats.bytes += bytes;
  if (!p.seen) {
    p.seen = true;
    p.last_sequence = sequence;
  } else if (sequence > p.last_sequence) {
    p.stats.lost += sequence - p.last_sequence - 1;
    p.last_sequence = sequence;
  } else if (p.last_sequence - sequence < options_.reorder_window) {
    ++p.stats.reordered;
    if (sequence != p.last_sequence && p.stats.lost > 0) --p.stats.lost;  // a late frame filled a gap
  } else {
    ++p.stats.resets;
    p.last_sequence = sequence;
  }
  std::int64_t latency_ns = 0;
  if (__builtin_sub_overflow(receive_wall_ns, capture_wall_ns, &latency_ns)) latency_ns = INT64_MAX;
  const double latency_ms = static_cast<double>(latency_ns) * 1e-6;
  if (p.latencies.size() < options_.latency_window) {
    p.latencies.push_back(latency_ms);
  } else {
    p.latencies[p.next] = latency_ms;
    p.next = (p.next + 1) % options_.latency_window;
  }
  p.arrivals.push_back(receive_wall_ns);
  const std::int64_t oldest = receive_wall_ns - ns_of(options_.rate_window);
  while (!p.arrivals.empty() && p.arrivals.front() < oldest) p.arrivals.pop_front();
}

void StreamStats::on_skip(const Channel& channel, std::uint64_t count) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto key = std::make_tuple(channel.room, channel.user, static_cast<int>(channel.stream));
  if (!channels_.contains(key) && channels_.size() >= kMaxStatsChannels) return;
  PerChannel& p = channels_[key];
  p.stats.channel = channel;
  p.stats.skipped += count;
}

ChannelStatistics StreamStats::finish(const PerChannel& p, std::chrono::milliseconds window) {
  ChannelStatistics s = p.stats;
  if (p.arrivals.size() >= 2) {
    const double span_s = static_cast<double>(p.arrivals.back() - p.arrivals.front()) * 1e-9;
    const double window_s = static_cast<double>(window.count()) * 1e-3;
    // Frames per second over the window (or over what has arrived, while the window fills).
    s.rate_hz = span_s > 0 ? static_cast<double>(p.arrivals.size() - 1) / std::min(std::max(span_s, 1e-9), window_s) : 0;
  }
  s.latency = summarize_latencies(p.latencies);
  return s;
}

std::vector<ChannelStatistics> StreamStats::snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ChannelStatistics> out;
  for (const auto& [k, p] : channels_) out.push_back(finish(p, options_.rate_window));
  return out;
}

ChannelStatistics StreamStats::total() const {
  std::lock_guard<std::mutex> lock(mu_);
  ChannelStatistics t;
  std::vector<double> all;
  for (const auto& [k, p] : channels_) {
    const ChannelStatistics s = finish(p, options_.rate_window);
    t.frames += s.frames;
    t.bytes += s.bytes;
    t.lost += s.lost;
    t.reordered += s.reordered;
    t.resets += s.resets;
    t.skipped += s.skipped;
    t.rate_hz += s.rate_hz;
    all.insert(all.end(), p.latencies.begin(), p.latencies.end());
  }
  t.latency = summarize_latencies(std::move(all));
  return t;
}

void StreamStats::clear() {
  std::lock_guard<std::mutex> lock(mu_);
  channels_.clear();
}

}  // namespace avateer::net
