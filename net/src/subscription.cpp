// Subscription: the RAII handle over one or more natsSubscriptions, and libnats's callbacks.
#include <climits>

#include "avateer/net/channel.h"
#include "subscription_state.h"

namespace avateer::net {
namespace {

using State = Subscription::State;

// Clears delivering_thread when the handler returns.
struct DeliveringMark {
  State& st;
  explicit DeliveringMark(State& s) : st(s) { st.delivering_thread.store(std::this_thread::get_id()); }
  ~DeliveringMark() { st.delivering_thread.store(std::thread::id()); }
};

extern "C" void on_message(natsConnection* nc, natsSubscription* /*sub*/, natsMsg* msg, void* closure) noexcept {
  auto* st = static_cast<State*>(closure);
  std::unique_ptr<natsMsg, decltype(&natsMsg_Destroy)> owned(msg, &natsMsg_Destroy);
  std::lock_guard lock(st->deliver_mu);
  if (st->closed) return;
  st->counters.received.fetch_add(1, std::memory_order_relaxed);
  const char* reply = natsMsg_GetReply(msg);
  const int len = natsMsg_GetDataLength(msg);
  const MessageView view{
      natsMsg_GetSubject(msg),
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(natsMsg_GetData(msg)), len > 0 ? static_cast<std::size_t>(len) : 0),
      reply ? std::string_view(reply) : std::string_view()};
  DeliveringMark mark(*st);
  st->handler(nc, view, st->counters);
}

extern "C" void on_complete(void* closure) noexcept {
  auto* st = static_cast<State*>(closure);
  std::shared_ptr<State> last;
  {
    std::lock_guard lock(st->life_mu);
    if (--st->open == 0) last = std::move(st->library_ref);
  }
  // `last` may free the State here, after every lock is released.
}

std::uint64_t read_dropped(State& st) {  // subs_mu held
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < st.subs.size(); ++i) {
    std::int64_t n = 0;
    if (natsSubscription_GetDropped(st.subs[i], &n) == NATS_OK && n >= st.dropped[i]) st.dropped[i] = n;
    sum += static_cast<std::uint64_t>(st.dropped[i]);
  }
  return sum;
}

// Unsubscribes and lets go of every natsSubscription (subs_mu held).
void close_subs(State& st) {
  st.dropped_after_reset = read_dropped(st);
  for (natsSubscription* s : st.subs) {
    (void)natsSubscription_Unsubscribe(s);  // fails harmlessly when the connection is closed
    natsSubscription_Destroy(s);            // libnats keeps its own reference until on_complete
  }
  st.subs.clear();
  st.dropped.clear();
}

}  // namespace

Subscription::Subscription() = default;
Subscription::Subscription(std::shared_ptr<State> state) : state_(std::move(state)) {}
Subscription::Subscription(Subscription&&) noexcept = default;

Subscription& Subscription::operator=(Subscription&& other) noexcept {
  if (this != &other) {
    reset();
    state_ = std::move(other.state_);
  }
  return *this;
}

Subscription::~Subscription() { reset(); }

bool Subscription::active() const { return state_ != nullptr; }

void Subscription::reset() {
  if (!state_) return;
  std::shared_ptr<State> st = std::move(state_);
  DeliveryHandler doomed;  // the user's callback dies here, on this thread, unless it is running
  if (st->delivering_thread.load() == std::this_thread::get_id()) {
    st->closed = true;  // called from our own callback: this thread holds deliver_mu already
  } else {
    std::lock_guard lock(st->deliver_mu);  // waits for a running callback
    st->closed = true;
    doomed = std::move(st->handler);
  }
  std::lock_guard lock(st->subs_mu);
  close_subs(*st);
}

SubscriptionStats Subscription::stats() const {
  SubscriptionStats s;
  if (!state_) return s;
  const SubscriptionCounters& c = state_->counters;
  s.received = c.received.load();
  s.delivered = c.delivered.load();
  s.malformed = c.malformed.load();
  s.lost = c.lost.load();
  s.sequence_resets = c.sequence_resets.load();
  std::lock_guard lock(state_->subs_mu);
  s.dropped = state_->subs.empty() ? state_->dropped_after_reset : read_dropped(*state_);
  return s;
}

Result<Subscription> detail::SubscriptionFactory::make(natsConnection* nc, std::span<const std::string> patterns, DeliveryHandler handler,
                                                       const SubscribeOptions& options) {
  if (patterns.empty()) return Error(ErrorKind::kInvalid, "subscribe", "patterns", "no subject to subscribe to");
  for (const std::string& p : patterns) {
    if (!is_valid_subject(p, SubjectUse::kSubscribe)) {
      return Error(ErrorKind::kInvalid, printable_subject(p), "", "not a valid NATS subject or pattern");
    }
  }
  if (options.pending_messages_limit <= 0 || options.pending_bytes_limit == 0 || options.pending_bytes_limit > static_cast<std::size_t>(INT_MAX)) {
    return Error(ErrorKind::kInvalid, "SubscribeOptions", "pending_messages_limit",
                 "expected positive pending limits (bytes at most " + std::to_string(INT_MAX) + ")");
  }
  auto st = std::make_shared<State>();
  st->handler = std::move(handler);
  st->library_ref = st;  // released by the last on_complete
  std::lock_guard subs_lock(st->subs_mu);
  for (const std::string& pattern : patterns) {
    natsSubscription* sub = nullptr;
    natsStatus s = natsConnection_Subscribe(&sub, nc, pattern.c_str(), on_message, st.get());
    if (s != NATS_OK) {
      Error e = nats_error(s, pattern, "subscribe");
      close_subs(*st);
      std::lock_guard life(st->life_mu);
      if (st->open == 0) st->library_ref.reset();
      return e;
    }
    {
      std::lock_guard life(st->life_mu);
      ++st->open;
    }
    s = natsSubscription_SetOnCompleteCB(sub, on_complete, st.get());
    if (s != NATS_OK) {
      // The connection closed between the two calls, and a callback may still be running on
      // this closure: leave this subscription's `open` count in place, so the State is never
      // freed (a small leak, in a rare race, instead of a use after free).
      Error e = nats_error(s, pattern, "subscribe");
      natsSubscription_Destroy(sub);
      close_subs(*st);
      return e;
    }
    st->subs.push_back(sub);
    st->dropped.push_back(0);
    s = natsSubscription_SetPendingLimits(sub, options.pending_messages_limit, static_cast<int>(options.pending_bytes_limit));
    if (s != NATS_OK) {
      Error e = nats_error(s, pattern, "set pending limits");
      close_subs(*st);
      return e;
    }
  }
  return Subscription(std::move(st));
}

}  // namespace avateer::net
