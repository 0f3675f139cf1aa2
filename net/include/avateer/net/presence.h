// avateer/net/presence.h — who is in a room: periodic announces, a live-user table, and `who`.
//
// Every publisher keeps its ChannelAnnounce (data_schema/wire.h) on the air:
//
//   avateer.<room>.<user>.announce   the announce, published at start and then every
//                                    announce.announce_period_ms (sequence + 1 each time)
//   avateer.<room>._who              a request/reply subject: every live publisher in the room
//                                    answers a request with its encoded announce
//
// A late joiner either waits for the next periodic announce (PresenceTracker) or asks the room
// at once (who()). A user not heard from for `gone_after` (3 s by default: three missed
// announces at the default period) counts as gone.
//
//   Result<Announcer> me = Announcer::start(client, announce);       // announces until destroyed
//   Result<PresenceTracker> room = PresenceTracker::start(client, {"lab"}, {
//       .on_join = [&](const schema::ChannelAnnounce& a) { fetch_assets_of(a); },
//       .on_leave = [&](const schema::ChannelAnnounce& a) { drop_avatar(a.user); }});
//   for (const PresenceUser& u : room->users()) draw(u.announce.user);
//   Result<WhoReply> now = who(client, "lab", std::chrono::milliseconds(300));  // every answer in 0.3 s
//
// Ownership: Announcer and PresenceTracker are RAII handles (movable, not copyable). Each keeps a
// reference to its Client, which must outlive it. Destroying one stops its thread and its
// subscription; after the destructor returns none of its callbacks runs again.
//
// Threading: Announcer runs one thread of its own (the periodic publish) and answers `_who` on a
// libnats delivery thread. PresenceTracker receives announces on a libnats delivery thread and
// looks for leavers on a thread of its own, every check_period. Their member functions may be
// called from any thread. on_join / on_leave are serialised (never concurrent, in the order the
// changes happened), run on either of those threads, must not throw, may call users(), and must
// not destroy the tracker.
//
// Failures are returned: kInvalid for a bad room or user name (field "room" / "user"), a bad
// announce (the field inside it, as encode_channel_announce() names it) or bad options; kIo when
// the connection is closed.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/channel.h"
#include "avateer/net/client.h"
#include "avateer/net/subscription.h"

namespace avateer::net {

// The third token of a room's who subject.
inline constexpr std::string_view kWhoToken = "_who";

// `avateer.<room>._who`. Fails (kInvalid, field "room") on an invalid room name.
Result<std::string> who_subject(std::string_view room);

// --- Announcer: keeps one publisher's announce on the air.

struct AnnouncerStats {
  std::uint64_t published = 0;       // announces handed to the connection
  std::uint64_t publish_failed = 0;  // publishes that failed (e.g. the reconnect buffer was full)
  std::uint64_t who_answered = 0;    // `_who` requests answered
  bool operator==(const AnnouncerStats&) const = default;
};

class Announcer {
 public:
  // Validates `announce` (as encode_channel_announce() does), starts answering
  // avateer.<announce.room>._who, publishes the announce once before returning, then again every
  // announce.announce_period_ms. The first announce carries announce.sequence; each later one
  // carries the previous sequence + 1. Fails (kInvalid) on an invalid announce, (kIo) when the
  // connection is closed. `client` must outlive the Announcer.
  static Result<Announcer> start(Client& client, schema::ChannelAnnounce announce);

  Announcer(Announcer&&) noexcept;
  Announcer& operator=(Announcer&&) noexcept;  // stops the announcer this one held first
  Announcer(const Announcer&) = delete;
  Announcer& operator=(const Announcer&) = delete;
  ~Announcer();  // stops the thread and the `_who` answers; returns once both have stopped

  // Replaces the announce (streams, ids, assets, period) and publishes it at once; the sequence
  // keeps counting from the announcer's own (announce.sequence is ignored). Fails (kInvalid) when
  // the announce is invalid or names another room or user (field "room" / "user"): a different
  // identity needs a new Announcer.
  Status update(schema::ChannelAnnounce announce);

  // The announce as last published (its sequence is the last one sent).
  schema::ChannelAnnounce current() const;
  AnnouncerStats stats() const;

  struct State;  // defined in net/src

 private:
  explicit Announcer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// --- PresenceTracker: the live users of a room (or of chosen users in it).

// One live user: its last announce, and when it arrived.
struct PresenceUser {
  schema::ChannelAnnounce announce;
  std::chrono::steady_clock::time_point last_seen;
  bool operator==(const PresenceUser&) const = default;
};

struct PresenceOptions {
  // A user with no announce for longer than this is gone (users() leaves it out, on_leave runs
  // at the next check). Must be > 0.
  std::chrono::milliseconds gone_after{3000};
  // How often the tracker's thread looks for users that have gone. Must be > 0.
  std::chrono::milliseconds check_period{250};
  // A user appeared (its first announce, or the first since it was gone). May be empty.
  std::function<void(const schema::ChannelAnnounce& announce)> on_join;
  // A user has gone; `last` is the last announce received from it. May be empty.
  std::function<void(const schema::ChannelAnnounce& last)> on_leave;
  // Passed to the announce subscription: limits and the malformed-announce callback.
  SubscribeOptions subscribe;
};

class PresenceTracker {
 public:
  // Subscribes to the announces of the channels `filter` selects (Client::subscribe_announce:
  // each announce is verified, and its room and user must match its subject). Fails (kInvalid)
  // on an invalid filter or options, (kIo) when the connection is closed.
  static Result<PresenceTracker> start(Client& client, const ChannelFilter& filter, PresenceOptions options = {});

  PresenceTracker(PresenceTracker&&) noexcept;
  PresenceTracker& operator=(PresenceTracker&&) noexcept;  // stops the tracker this one held first
  PresenceTracker(const PresenceTracker&) = delete;
  PresenceTracker& operator=(const PresenceTracker&) = delete;
  ~PresenceTracker();  // stops the subscription and the checker thread

  // A snapshot of the users heard from within gone_after, sorted by user name.
  std::vector<PresenceUser> users() const;
  // One user, when live.
  std::optional<PresenceUser> find(std::string_view user) const;
  // The announce subscription's counters: malformed counts announces refused unread.
  SubscriptionStats stats() const;

  struct State;  // defined in net/src

 private:
  explicit PresenceTracker(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// --- who: ask a room who is there.

// The most replies who() keeps; further ones are counted in WhoReply::overflow.
inline constexpr std::size_t kMaxWhoReplies = 4096;

struct WhoReply {
  // Every verified reply, sorted by user (then sequence). Two entries for one user mean two
  // publishers claim that user.
  std::vector<schema::ChannelAnnounce> announces;
  // Replies that were not a valid announce of this room (failed verification, another room,
  // above schema::kMaxMessageBytes). The server's empty "no responders" notice is not counted.
  std::size_t malformed = 0;
  std::size_t overflow = 0;  // valid replies beyond kMaxWhoReplies, dropped
};

// Sends one request on avateer.<room>._who with a fresh private reply subject (_INBOX.<random>)
// and collects every reply that arrives within `timeout`; always waits the whole timeout (an
// empty room gives an empty list). Fails (kInvalid, field "room") on an invalid room name or a
// timeout <= 0, (kIo) when the connection is closed.
Result<WhoReply> who(Client& client, std::string_view room, std::chrono::milliseconds timeout);

}  // namespace avateer::net
