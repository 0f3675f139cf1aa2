// avateer/net/stream_stats.h — what a renderer measures of the channels it receives, and the
// latest-wins mailbox that keeps a slow renderer on the newest frame.
//
//   StreamStats stats;
//   LatestWins<schema::FaceFrame> faces;
//   client.subscribe_face({"lab"}, [&](const Channel& ch, schema::FaceFrame f) {
//     stats.on_frame(ch, f.sequence, f.capture_time_ns + offset_of(ch.user), wall_clock_ns(), 0);
//     if (faces.put(ch, std::move(f))) stats.on_skip(ch);   // the previous frame was never drawn
//   });
//   for (auto& [ch, f] : faces.take_all()) draw(ch, f);    // the render loop, at its own pace
//   for (const ChannelStatistics& s : stats.snapshot()) print(s);
//
// Sequence numbers (wire.md: +1 per frame per publisher) give three separate counts:
//   lost       frames never seen: when s follows p and s > p + 1, s - p - 1 more are lost; a late
//              frame that fills such a gap takes its count back off (then it counts as reordered);
//   reordered  frames that arrived after a later one (p - reorder_window < s <= p);
//   resets     a jump back of more than reorder_window (a restarted publisher): tracking restarts.
// Skips are frames that arrived but were replaced in a LatestWins mailbox before being taken:
// received, not lost.
//
// Latency: receive wall-clock time minus capture wall-clock time (the frame's capture_time_ns on
// the capturer's monotonic clock plus the announce's wall_clock_offset_ns, wire.md), so it is
// end to end when the machines' wall clocks agree (NTP); on one machine it is exact.
//
// Thread safety: every member may be called from any thread (one mutex).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "avateer/net/channel.h"

namespace avateer::net {

// Nanoseconds of std::chrono::system_clock / steady_clock, and their difference now (what an
// announce carries as wall_clock_offset_ns).
std::int64_t wall_clock_ns();
std::int64_t monotonic_ns();
std::int64_t wall_clock_offset_ns();

struct LatencySummary {
  std::uint64_t samples = 0;  // in the window the percentiles are taken over
  double mean_ms = 0, p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;
};

// Percentiles (nearest rank) of latencies in milliseconds; zeros for no samples.
LatencySummary summarize_latencies(std::vector<double> latencies_ms);

struct ChannelStatistics {
  Channel channel;
  std::uint64_t frames = 0;  // frames seen (on_frame calls)
  std::uint64_t bytes = 0;
  std::uint64_t lost = 0, reordered = 0, resets = 0, skipped = 0;
  double rate_hz = 0;      // frames per second over the last rate_window
  LatencySummary latency;  // over the last latency_window frames
};

// Channels StreamStats keeps at most (frames of further channels are not counted), so that a
// publisher inventing user names cannot make it grow without bound.
inline constexpr std::size_t kMaxStatsChannels = 4096;

struct StreamStatsOptions {
  std::chrono::milliseconds rate_window{2000};
  std::size_t latency_window = 8192;  // latency samples kept per channel (a ring)
  std::uint64_t reorder_window = 64;  // see the file comment
};

class StreamStats {
 public:
  explicit StreamStats(const StreamStatsOptions& options = {});
  // One frame of `channel`: its sequence, capture and receive times on one wall clock (ns), size.
  void on_frame(const Channel& channel, std::uint64_t sequence, std::int64_t capture_wall_ns, std::int64_t receive_wall_ns, std::size_t bytes);
  void on_skip(const Channel& channel, std::uint64_t count = 1);
  // Every channel seen, ordered by (room, user, stream).
  std::vector<ChannelStatistics> snapshot() const;
  // All channels together (channel left empty; rate summed; latency over every kept sample).
  ChannelStatistics total() const;
  void clear();

 private:
  struct PerChannel {
    ChannelStatistics stats;
    bool seen = false;
    std::uint64_t last_sequence = 0;
    std::vector<double> latencies;  // ring of latency_window
    std::size_t next = 0;
    std::deque<std::int64_t> arrivals;  // receive times within the rate window
  };
  static ChannelStatistics finish(const PerChannel& p, std::chrono::milliseconds window);
  StreamStatsOptions options_;
  mutable std::mutex mu_;
  std::map<std::tuple<std::string, std::string, int>, PerChannel> channels_;
};

// A mailbox of the newest frame per channel. put() from the delivery thread, take_all() from the
// render loop; a frame replaced before it was taken is a skip (put returns true then).
template <class Frame>
class LatestWins {
 public:
  bool put(const Channel& channel, Frame frame) {
    std::lock_guard<std::mutex> lock(mu_);
    auto& slot = slots_[key(channel)];
    const bool skipped = slot.fresh;
    slot.channel = channel;
    slot.frame = std::move(frame);
    slot.fresh = true;
    if (skipped) ++skipped_;
    return skipped;
  }
  // The frames not taken yet, one per channel (the newest), in (room, user, stream) order.
  std::vector<std::pair<Channel, Frame>> take_all() {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<std::pair<Channel, Frame>> out;
    for (auto& [k, slot] : slots_) {
      if (!slot.fresh) continue;
      out.emplace_back(slot.channel, slot.frame);
      slot.fresh = false;
    }
    return out;
  }
  std::uint64_t skipped() const {
    std::lock_guard<std::mutex> lock(mu_);
    return skipped_;
  }

 private:
  struct Slot {
    Channel channel;
    Frame frame{};
    bool fresh = false;
  };
  static std::tuple<std::string, std::string, int> key(const Channel& c) { return {c.room, c.user, static_cast<int>(c.stream)}; }
  mutable std::mutex mu_;
  std::map<std::tuple<std::string, std::string, int>, Slot> slots_;
  std::uint64_t skipped_ = 0;
};

}  // namespace avateer::net
