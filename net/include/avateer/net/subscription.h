// avateer/net/subscription.h — what a subscriber receives, and the handle that keeps it coming.
//
// A `Subscription` is an RAII handle returned by Client::subscribe() and friends (client.h):
// while it lives, its callback is called for each message; destroying it (or reset()) stops
// delivery. It is movable, not copyable; a default-constructed Subscription is empty.
//
//   Result<Subscription> sub = client.subscribe_body({"lab"}, [&](const Channel& ch, schema::SkeletonFrame f) {
//     latest[ch.user] = std::move(f);          // runs on a libnats delivery thread
//   });
//   ...
//   SubscriptionStats s = sub->stats();        // any thread
//   sub->reset();                               // after this returns, the callback never runs again
//
// Threading (libnats 3.4):
// - Each NATS subscription has its own delivery thread, created by libnats, and the callback runs
//   there (unless NATS_DEFAULT_TO_LIB_MSG_DELIVERY is set in the environment: then libnats's
//   shared pool of delivery threads runs it, still one thread per subscription). A Subscription made from several subjects (a filter naming several
//   users) has one thread per subject, but avateer serialises them: callbacks of one Subscription never run concurrently, and each subject's messages
//   arrive in the order the server sent them.
// - Callbacks of different Subscriptions may run concurrently.
// - A callback must not throw (the call is noexcept: an exception ends the program) and should
//   return quickly: while it runs, further messages wait in libnats's per-subscription queue,
//   bounded by SubscribeOptions::pending_*_limit; beyond that libnats drops them (counted in
//   SubscriptionStats::dropped). There is no queue of avateer's own; latest-wins delivery can be
//   built on this callback without another copy.
// - Destruction and reset() wait for a callback that is running on another thread to return, so
//   do not destroy a Subscription while holding a lock its callback takes. A callback may destroy
//   its own Subscription (no wait then).
// - stats() may be called from any thread while callbacks run (the counters are atomics). The
//   handle itself is not safe to share: reset(), moving and destroying must not race with
//   another call on the same handle.
//
// A Subscription may outlive its Client: the Client's destruction closes the connection, the
// callback stops, and the handle stays valid (stats() still answers).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string_view>

#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/stream_stats.h"

namespace avateer::net {

namespace detail {
struct SubscriptionFactory;  // net/src: the only maker of non-empty Subscriptions
}  // namespace detail

// One received message. The views are valid only during the callback; copy what you keep.
struct MessageView {
  std::string_view subject;            // the subject it was published on (never a wildcard)
  std::span<const std::uint8_t> data;  // the payload, as published; no alignment guaranteed
  std::string_view reply;              // the reply subject of a request; empty otherwise
};

// Counters of one Subscription since it was made. For every subscription
// received == delivered + malformed.
struct SubscriptionStats {
  std::uint64_t received = 0;   // messages libnats handed to avateer
  std::uint64_t delivered = 0;  // callbacks made
  // Messages refused before the callback: larger than SubscribeOptions::max_message_bytes, a
  // subject that is not a channel of the right stream, a payload the FlatBuffers verifier or the
  // field validation rejects, or a `user` field that differs from the subject's user (typed
  // subscriptions); a request without a reply subject (serve()).
  std::uint64_t malformed = 0;
  // Messages libnats discarded before avateer saw them because this subscriber fell behind
  // (its pending limits). Read from libnats when stats() is called; after the connection closes,
  // the last value read is kept.
  std::uint64_t dropped = 0;
  // Typed body and face subscriptions: frames missing from a publisher's sequence. When frame
  // `s` follows frame `p` on the same subject and s > p + 1, lost grows by s - p - 1.
  std::uint64_t lost = 0;
  // Typed body and face subscriptions: frames whose sequence was not above the previous frame's
  // on the same subject (a restarted publisher, or two publishers on one subject). Tracking starts
  // again from that frame; such frames are still delivered.
  std::uint64_t sequence_resets = 0;
  bool operator==(const SubscriptionStats&) const = default;
};

struct SubscribeOptions {
  // libnats's per-subscription queue between its reader thread and the callback: messages
  // beyond either limit are dropped (SubscriptionStats::dropped). Defaults as libnats's.
  int pending_messages_limit = 65536;
  std::size_t pending_bytes_limit = std::size_t{64} << 20;
  // Typed subscriptions and serve(): a larger payload is counted malformed without decoding.
  std::size_t max_message_bytes = schema::kMaxMessageBytes;
  // Typed subscriptions and serve(): told why each malformed message was refused (source = the
  // subject). Runs on the delivery thread, serialised with the callback; must not throw.
  std::function<void(const Error&)> on_malformed;
  // Typed body and face subscriptions: every delivered frame is also counted here, per channel
  // (rate, loss, reordering, end-to-end latency percentiles: stream_stats.h; skips are the
  // renderer's to count, LatestWins::put says when). The capture wall-clock time is the frame's
  // capture_time_ns plus capture_clock_offset(channel): by default this machine's own offset,
  // right for capturers on this machine; give the offset from the user's ChannelAnnounce
  // (wall_clock_offset_ns) for remote ones. May be empty (no per-channel statistics).
  std::shared_ptr<StreamStats> channel_stats;
  std::function<std::int64_t(const Channel&)> capture_clock_offset;
};

class Subscription {
 public:
  Subscription();
  Subscription(Subscription&&) noexcept;
  Subscription& operator=(Subscription&&) noexcept;  // resets this one first
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  ~Subscription();  // reset()

  // Whether this handle holds a subscription (false when default-constructed, moved from or reset).
  bool active() const;
  // Unsubscribes. After reset() returns the callback is not running and never runs again
  // (unless reset() is called from that very callback, which is allowed). Idempotent.
  void reset();
  // A snapshot of the counters (zeros for an empty handle).
  SubscriptionStats stats() const;

  struct State;  // defined in net/src

 private:
  friend struct detail::SubscriptionFactory;
  explicit Subscription(std::shared_ptr<State> state);
  std::shared_ptr<State> state_;
};

}  // namespace avateer::net
