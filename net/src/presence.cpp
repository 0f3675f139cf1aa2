// Presence: Announcer (periodic announce + `_who` answers), PresenceTracker, who().
#include "avateer/net/presence.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>
#include <random>
#include <stop_token>
#include <thread>
#include <utility>

#include "avateer/data_schema/names.h"

namespace avateer::net {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kInboxTokenChars = 22;

// "_INBOX.<22 random [A-Za-z0-9]>": a reply subject no one else subscribes to.
std::string make_inbox() {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::random_device device;
  std::mt19937_64 rng((static_cast<std::uint64_t>(device()) << 32) ^ device());
  std::uniform_int_distribution<std::size_t> pick(0, sizeof kAlphabet - 2);
  std::string s = "_INBOX.";
  for (std::size_t i = 0; i < kInboxTokenChars; ++i) s += kAlphabet[pick(rng)];
  return s;
}

Status check_positive(std::chrono::milliseconds d, const char* source, const char* field) {
  if (d.count() > 0) return Ok{};
  return Error(ErrorKind::kInvalid, source, field, "expected > 0 ms, found " + std::to_string(d.count()));
}

}  // namespace

Result<std::string> who_subject(std::string_view room) {
  if (!schema::is_valid_channel_name(room)) {
    return Error(ErrorKind::kInvalid, "who", "room", "\"" + printable_subject(room) + "\" is not 1-64 of [A-Za-z0-9_-]");
  }
  std::string s(kSubjectPrefix);
  s.append(".").append(room).append(".").append(kWhoToken);
  return s;
}

// --- Announcer

struct Announcer::State {
  Client* client = nullptr;
  std::string who;  // avateer.<room>._who

  mutable std::mutex mu;
  std::condition_variable_any wake;
  schema::ChannelAnnounce latest;  // under mu: as last published (or about to be, at start)
  bool dirty = false;              // under mu: update() asks for a publish now

  std::atomic<std::uint64_t> published{0}, publish_failed{0}, who_answered{0};

  // Declared last: destroyed first (the thread stops, then the `_who` answers), while the
  // members above are still alive.
  Subscription who_sub;
  std::jthread thread;

  // Publishes `a` and counts the outcome.
  Status publish(const schema::ChannelAnnounce& a) {
    Status s = client->publish_announce(a);
    (s ? published : publish_failed).fetch_add(1, std::memory_order_relaxed);
    return s;
  }

  void run(std::stop_token stop) {
    std::unique_lock lock(mu);
    while (!stop.stop_requested()) {
      const auto period = std::chrono::milliseconds(latest.announce_period_ms);
      wake.wait_for(lock, stop, period, [&] { return dirty; });
      if (stop.stop_requested()) return;
      dirty = false;
      ++latest.sequence;
      const schema::ChannelAnnounce a = latest;
      lock.unlock();
      (void)publish(a);  // a failure is counted; the next period tries again
      lock.lock();
    }
  }

  std::vector<std::uint8_t> answer_who() {
    schema::ChannelAnnounce a;
    {
      std::lock_guard lock(mu);
      a = latest;
    }
    Result<std::vector<std::uint8_t>> bytes = schema::encode_channel_announce(a);  // validated before: cannot fail
    who_answered.fetch_add(1, std::memory_order_relaxed);
    return bytes ? std::move(bytes).value() : std::vector<std::uint8_t>{};
  }
};

Result<Announcer> Announcer::start(Client& client, schema::ChannelAnnounce announce) {
  Result<std::string> announce_subject = channel_subject(announce.room, announce.user, Stream::kAnnounce);
  if (!announce_subject) return announce_subject.error();
  if (Result<std::vector<std::uint8_t>> bytes = schema::encode_channel_announce(announce); !bytes) {
    return bytes.error().with_source(announce_subject.value());
  }
  Result<std::string> who = who_subject(announce.room);
  if (!who) return who.error();

  auto state = std::make_unique<State>();
  state->client = &client;
  state->who = who.value();
  state->latest = std::move(announce);
  State* raw = state.get();
  Result<Subscription> sub = client.serve(state->who, [raw](const MessageView&) { return raw->answer_who(); });
  if (!sub) return sub.error();
  state->who_sub = std::move(sub).value();
  if (Status s = state->publish(state->latest); !s) return s.error();
  state->thread = std::jthread([raw](std::stop_token stop) { raw->run(stop); });
  return Announcer(std::move(state));
}

Announcer::Announcer(std::unique_ptr<State> state) : state_(std::move(state)) {}
Announcer::Announcer(Announcer&&) noexcept = default;
Announcer& Announcer::operator=(Announcer&&) noexcept = default;
Announcer::~Announcer() = default;

Status Announcer::update(schema::ChannelAnnounce announce) {
  Result<std::string> subject = channel_subject(announce.room, announce.user, Stream::kAnnounce);
  if (!subject) return subject.error();
  std::lock_guard lock(state_->mu);
  const schema::ChannelAnnounce& old = state_->latest;
  if (announce.room != old.room) {
    return Error(ErrorKind::kInvalid, "Announcer::update", "room", "expected \"" + old.room + "\", found \"" + announce.room + "\"");
  }
  if (announce.user != old.user) {
    return Error(ErrorKind::kInvalid, "Announcer::update", "user", "expected \"" + old.user + "\", found \"" + announce.user + "\"");
  }
  announce.sequence = old.sequence;  // run() adds one before publishing
  if (Result<std::vector<std::uint8_t>> bytes = schema::encode_channel_announce(announce); !bytes) {
    return bytes.error().with_source(subject.value());
  }
  state_->latest = std::move(announce);
  state_->dirty = true;
  state_->wake.notify_all();
  return Ok{};
}

schema::ChannelAnnounce Announcer::current() const {
  std::lock_guard lock(state_->mu);
  return state_->latest;
}

AnnouncerStats Announcer::stats() const { return {state_->published.load(), state_->publish_failed.load(), state_->who_answered.load()}; }

// --- PresenceTracker

struct PresenceTracker::State {
  PresenceOptions options;

  mutable std::mutex mu;                      // guards users
  std::map<std::string, PresenceUser> users;  // everyone not yet found gone by the checker

  // Held while a change is decided and its callbacks run: joins and leaves are serialised and
  // reported in the order they happened.
  std::mutex event_mu;
  std::condition_variable_any wake;  // the checker's sleep (waits on event_mu)

  // Declared last: destroyed first (the checker stops, then the subscription).
  Subscription sub;
  std::jthread checker;

  bool live(const PresenceUser& u, Clock::time_point now) const { return now - u.last_seen <= options.gone_after; }

  void on_announce(schema::ChannelAnnounce a) {
    const Clock::time_point now = Clock::now();
    std::lock_guard events(event_mu);
    std::optional<schema::ChannelAnnounce> stale;  // a leaver the checker has not reported yet
    bool joined = false;
    {
      std::lock_guard lock(mu);
      auto it = users.find(a.user);
      if (it == users.end()) {
        joined = true;
        users.emplace(a.user, PresenceUser{a, now});
      } else {
        if (!live(it->second, now)) {
          stale = std::move(it->second.announce);
          joined = true;
        }
        it->second = PresenceUser{a, now};
      }
    }
    if (stale && options.on_leave) options.on_leave(*stale);
    if (joined && options.on_join) options.on_join(a);
  }

  void run(std::stop_token stop) {
    std::unique_lock events(event_mu);
    while (!stop.stop_requested()) {
      wake.wait_for(events, stop, options.check_period, [] { return false; });
      if (stop.stop_requested()) return;
      const Clock::time_point now = Clock::now();
      std::vector<schema::ChannelAnnounce> gone;
      {
        std::lock_guard lock(mu);
        for (auto it = users.begin(); it != users.end();) {
          if (live(it->second, now)) {
            ++it;
          } else {
            gone.push_back(std::move(it->second.announce));
            it = users.erase(it);
          }
        }
      }
      if (options.on_leave) {
        for (const schema::ChannelAnnounce& a : gone) options.on_leave(a);
      }
    }
  }
};

Result<PresenceTracker> PresenceTracker::start(Client& client, const ChannelFilter& filter, PresenceOptions options) {
  if (Status s = check_positive(options.gone_after, "PresenceOptions", "gone_after"); !s) return s.error();
  if (Status s = check_positive(options.check_period, "PresenceOptions", "check_period"); !s) return s.error();
  auto state = std::make_unique<State>();
  const SubscribeOptions subscribe = options.subscribe;
  state->options = std::move(options);
  State* raw = state.get();
  Result<Subscription> sub = client.subscribe_announce(
      filter, [raw](const Channel&, schema::ChannelAnnounce a) { raw->on_announce(std::move(a)); }, subscribe);
  if (!sub) return sub.error();
  state->sub = std::move(sub).value();
  state->checker = std::jthread([raw](std::stop_token stop) { raw->run(stop); });
  return PresenceTracker(std::move(state));
}

PresenceTracker::PresenceTracker(std::unique_ptr<State> state) : state_(std::move(state)) {}
PresenceTracker::PresenceTracker(PresenceTracker&&) noexcept = default;
PresenceTracker& PresenceTracker::operator=(PresenceTracker&&) noexcept = default;
PresenceTracker::~PresenceTracker() = default;

std::vector<PresenceUser> PresenceTracker::users() const {
  const Clock::time_point now = Clock::now();
  std::vector<PresenceUser> out;
  std::lock_guard lock(state_->mu);
  for (const auto& [name, u] : state_->users) {
    if (state_->live(u, now)) out.push_back(u);
  }
  return out;
}

std::optional<PresenceUser> PresenceTracker::find(std::string_view user) const {
  const Clock::time_point now = Clock::now();
  std::lock_guard lock(state_->mu);
  auto it = state_->users.find(std::string(user));
  if (it == state_->users.end() || !state_->live(it->second, now)) return std::nullopt;
  return it->second;
}

SubscriptionStats PresenceTracker::stats() const { return state_->sub.stats(); }

// --- who

Result<WhoReply> who(Client& client, std::string_view room, std::chrono::milliseconds timeout) {
  Result<std::string> subject = who_subject(room);
  if (!subject) return subject.error();
  if (Status s = check_positive(timeout, "who", "timeout"); !s) return s.error();

  struct Collected {
    std::mutex mu;
    WhoReply reply;
  } collected;
  const std::string room_s(room);
  const std::string inbox = make_inbox();
  Result<Subscription> sub = client.subscribe(inbox, [&](const MessageView& m) {
    if (m.data.empty()) return;  // the server's "no responders" notice (a header-only message)
    Result<schema::ChannelAnnounce> a = m.data.size() > schema::kMaxMessageBytes
                                            ? Result<schema::ChannelAnnounce>(Error(ErrorKind::kTooLarge, subject.value(), "", "reply too large"))
                                            : schema::decode_channel_announce(m.data, subject.value());
    std::lock_guard lock(collected.mu);
    WhoReply& r = collected.reply;
    if (!a || a->room != room_s) {
      ++r.malformed;
    } else if (r.announces.size() >= kMaxWhoReplies) {
      ++r.overflow;
    } else {
      r.announces.push_back(std::move(a).value());
    }
  });
  if (!sub) return sub.error().with_source(subject.value());
  // The SUB goes out before the PUB on the same connection, so the server routes every reply.
  if (Status s = client.publish_request(subject.value(), inbox, {}); !s) return s.error();
  std::this_thread::sleep_for(timeout);
  sub->reset();  // after this the callback never runs again: `collected` is ours

  WhoReply out = std::move(collected.reply);
  std::sort(out.announces.begin(), out.announces.end(), [](const schema::ChannelAnnounce& a, const schema::ChannelAnnounce& b) {
    return a.user != b.user ? a.user < b.user : a.sequence < b.sequence;
  });
  return out;
}

}  // namespace avateer::net
