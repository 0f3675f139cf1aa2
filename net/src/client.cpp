// Client: connect, connection events, raw publish and subscribe, flush, request and reply.
#include "avateer/net/client.h"

#include <climits>
#include <cmath>
#include <condition_variable>
#include <random>

#include "avateer/net/security.h"
#include "client_impl.h"

namespace avateer::net {
namespace {

constexpr auto kCloseEventWait = std::chrono::seconds(5);
// Connections tried when the server's nonces keep having signatures libnats cannot send (each
// does with probability 1/256).
constexpr int kNkeyLoginAttempts = 8;

Error invalid_option(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "ClientOptions", field, what); }

// Credentials and TLS. Passwords are never quoted in errors.
Status check_credentials(const ClientOptions& o) {
  const std::string safe = "1-" + std::to_string(kMaxCredentialBytes) + " printable ASCII characters other than '\"' and '\\'";
  if (!o.user.empty() && !is_safe_nats_credential(o.user)) return invalid_option("user", "expected " + safe);
  if (!o.password.empty() && o.user.empty()) return invalid_option("user", "a password needs a user");
  if (!o.password.empty() && !is_safe_nats_credential(o.password)) {
    return invalid_option("password", "expected " + safe + " (libnats sends it unescaped)");
  }
  if (o.nkey_public.empty() != o.nkey_seed_file.empty()) {
    return invalid_option(o.nkey_public.empty() ? "nkey_public" : "nkey_seed_file", "an nkey needs both nkey_public and nkey_seed_file");
  }
  if (!o.nkey_public.empty()) {
    if (!o.user.empty()) return invalid_option("nkey_public", "expected either user/password or an nkey, not both");
    if (!is_valid_user_nkey(o.nkey_public)) {
      return invalid_option("nkey_public",
                            "\"" + printable_subject(o.nkey_public) + "\" is not a user nkey (56 base32 characters starting with 'U')");
    }
  }
  const ClientTlsOptions& t = o.tls;
  if (!t.enabled && (!t.ca_file.empty() || !t.cert_file.empty() || !t.key_file.empty() || !t.hostname.empty())) {
    return invalid_option("tls.enabled", "TLS files or a hostname are given but tls.enabled is false");
  }
  if (t.cert_file.empty() != t.key_file.empty()) {
    return invalid_option(t.cert_file.empty() ? "tls.cert_file" : "tls.key_file", "a client certificate needs both cert_file and key_file");
  }
  return Ok{};
}

Status check_options(const ClientOptions& o) {
  const ReconnectOptions& r = o.reconnect;
  if (o.connect_timeout.count() <= 0) return invalid_option("connect_timeout", "expected > 0 ms");
  if (o.ping_interval.count() <= 0) return invalid_option("ping_interval", "expected > 0 ms");
  if (o.max_pings_out < 1) return invalid_option("max_pings_out", "expected >= 1");
  if (r.max_attempts < -1) return invalid_option("reconnect.max_attempts", "expected -1 (forever) or >= 0");
  if (r.initial_delay.count() < 0 || r.max_delay < r.initial_delay) {
    return invalid_option("reconnect.max_delay", "expected 0 <= initial_delay <= max_delay");
  }
  if (!(r.multiplier >= 1.0) || !std::isfinite(r.multiplier)) return invalid_option("reconnect.multiplier", "expected a finite value >= 1");
  if (r.jitter.count() < 0) return invalid_option("reconnect.jitter", "expected >= 0 ms");
  if (r.buffer_bytes == 0 || r.buffer_bytes > static_cast<std::size_t>(INT_MAX)) {
    return invalid_option("reconnect.buffer_bytes", "expected 1.." + std::to_string(INT_MAX));
  }
  return check_credentials(o);
}

Status set_tls(natsOptions* raw, const ClientTlsOptions& t) {
  if (!t.enabled) return Ok{};
  natsStatus s = natsOptions_SetSecure(raw, true);
  if (s != NATS_OK) return detail::nats_error(s, "ClientOptions", "tls.enabled: set up TLS");
  if (!t.ca_file.empty() && (s = natsOptions_LoadCATrustedCertificates(raw, t.ca_file.c_str())) != NATS_OK) {
    return detail::nats_error(s, t.ca_file.string(), "tls.ca_file: load the CA certificates");
  }
  if (!t.cert_file.empty() && (s = natsOptions_LoadCertificatesChain(raw, t.cert_file.c_str(), t.key_file.c_str())) != NATS_OK) {
    return detail::nats_error(s, t.cert_file.string(), "tls.cert_file: load the client certificate and key (" + t.key_file.string() + ")");
  }
  if (!t.hostname.empty() && (s = natsOptions_SetExpectedHostname(raw, t.hostname.c_str())) != NATS_OK) {
    return detail::nats_error(s, "ClientOptions", "tls.hostname: set the expected host name");
  }
  return Ok{};
}

std::string connected_url_of(natsConnection* nc) {
  char buf[512] = {0};
  if (nc == nullptr || natsConnection_GetConnectedUrl(nc, buf, sizeof buf) != NATS_OK) return {};
  return std::string(buf);
}

// libnats's connection callbacks; closure = ConnectionEvents*. They run on libnats's process-wide
// event thread, except the reconnect delay (the connection's reconnect thread).

extern "C" void on_disconnected(natsConnection* nc, void* closure) noexcept {
  auto* ev = static_cast<detail::ConnectionEvents*>(closure);
  const char* text = nullptr;
  const natsStatus last = natsConnection_GetLastError(nc, &text);
  std::string what = "connection lost";
  // A permissions violation (NATS_NOT_PERMITTED) never drops the connection: it is not the reason.
  if (last != NATS_OK && last != NATS_NOT_PERMITTED) what += std::string(": ") + (text && *text ? text : natsStatus_GetText(last));
  ev->emit({ConnectionEventKind::kDisconnected, ev->url, what});
}

extern "C" void on_reconnected(natsConnection* nc, void* closure) noexcept {
  auto* ev = static_cast<detail::ConnectionEvents*>(closure);
  ev->emit({ConnectionEventKind::kReconnected, connected_url_of(nc), "reconnected"});
}

extern "C" void on_closed(natsConnection* /*nc*/, void* closure) noexcept {
  auto* ev = static_cast<detail::ConnectionEvents*>(closure);
  ev->emit({ConnectionEventKind::kClosed, ev->url, "connection closed"});
  std::shared_ptr<detail::ConnectionEvents> last;
  {
    std::lock_guard lock(ev->mu);
    ev->closed = true;
    last = std::move(ev->library_ref);
  }
  ev->closed_cv.notify_all();
  // `last` may free the events here; notify_all() above ran while they were alive.
}

// `sub` is never dereferenced: libnats 3.4.1 posts a slow-consumer error without holding a
// reference to the subscription, so by the time this runs the subscription may have been
// destroyed (seen as a crash in natsSubscription_GetSubject). SubscriptionStats::dropped says
// which subscription dropped messages.
// A server -ERR (e.g. 'Permissions Violation for Publish to "..."', NATS_NOT_PERMITTED) comes with
// sub = NULL; its text is only in the connection's last error, which the next error overwrites.
extern "C" void on_async_error(natsConnection* nc, natsSubscription* sub, natsStatus err, void* closure) noexcept {
  auto* ev = static_cast<detail::ConnectionEvents*>(closure);
  std::string what = natsStatus_GetText(err);
  if (err == NATS_SLOW_CONSUMER) {
    if (sub != nullptr) what += ": a subscription reached its pending limits and dropped messages";
  } else {
    const char* text = nullptr;
    if (natsConnection_GetLastError(nc, &text) == err && text != nullptr && *text != '\0' && what != text) what += std::string(": ") + text;
  }
  ev->emit({ConnectionEventKind::kError, ev->url, what});
}

extern "C" std::int64_t on_reconnect_delay(natsConnection* /*nc*/, int attempts, void* closure) noexcept {
  auto* ev = static_cast<detail::ConnectionEvents*>(closure);
  return ev->next_reconnect_delay(attempts);
}

}  // namespace

namespace detail {

void ConnectionEvents::emit(const ConnectionEvent& event) {
  std::unique_lock lock(mu);
  if (!enabled || !on_event) return;
  dispatching_thread.store(std::this_thread::get_id());
  on_event(event);
  dispatching_thread.store(std::thread::id());
}

std::int64_t ConnectionEvents::next_reconnect_delay(int pass) {
  std::int64_t ms = reconnect_delay(reconnect, pass).count();
  if (reconnect.jitter.count() > 0) {
    std::lock_guard lock(rng_mu);
    ms += std::uniform_int_distribution<std::int64_t>(0, reconnect.jitter.count())(rng);
  }
  return ms;
}

}  // namespace detail

std::chrono::milliseconds reconnect_delay(const ReconnectOptions& options, int pass) {
  const double base = static_cast<double>(options.initial_delay.count());
  const double grown = base * std::pow(options.multiplier, std::max(0, pass - 1));
  const double capped = std::min(grown, static_cast<double>(options.max_delay.count()));
  return std::chrono::milliseconds(static_cast<std::int64_t>(capped));
}

const char* to_string(ConnectionEventKind kind) {
  switch (kind) {
    case ConnectionEventKind::kDisconnected: return "disconnected";
    case ConnectionEventKind::kReconnected: return "reconnected";
    case ConnectionEventKind::kClosed: return "closed";
    case ConnectionEventKind::kError: return "error";
  }
  return "?";
}

Client::Impl::~Impl() {
  if (nc == nullptr) return;
  const bool on_event_thread = events->dispatching_thread.load() == std::this_thread::get_id();
  natsConnection_Close(nc);  // joins the reader, flusher and reconnect threads; posts kClosed
  if (on_event_thread) {
    events->enabled = false;  // this thread holds events->mu (inside emit)
  } else {
    std::unique_lock lock(events->mu);
    events->closed_cv.wait_for(lock, kCloseEventWait, [&] { return events->closed; });
    events->enabled = false;  // no callback of the user's after ~Client
  }
  natsConnection_Destroy(nc);
}

Result<Client> Client::connect(std::string_view url, const ClientOptions& options) {
  const std::string url_s(url);
  if (url_s.empty()) return Error(ErrorKind::kInvalid, "connect", "url", "empty URL (expected nats://host:port)");
  if (Status s = check_options(options); !s) return s.error();

  auto events = std::make_shared<detail::ConnectionEvents>();
  events->url = url_s;
  events->on_event = options.on_event;
  events->reconnect = options.reconnect;
  events->rng.seed(std::random_device{}());

  natsOptions* raw = nullptr;
  natsStatus s = natsOptions_Create(&raw);
  if (s != NATS_OK) return detail::nats_error(s, url_s, "create connection options");
  std::unique_ptr<natsOptions, decltype(&natsOptions_Destroy)> opts(raw, &natsOptions_Destroy);
  const ReconnectOptions& r = options.reconnect;
  void* closure = events.get();
  if (s == NATS_OK) s = natsOptions_SetURL(raw, url_s.c_str());
  if (s == NATS_OK && !options.name.empty()) s = natsOptions_SetName(raw, options.name.c_str());
  if (s == NATS_OK) s = natsOptions_SetTimeout(raw, detail::to_nats_ms(options.connect_timeout));
  if (s == NATS_OK) s = natsOptions_SetPingInterval(raw, detail::to_nats_ms(options.ping_interval));
  if (s == NATS_OK) s = natsOptions_SetMaxPingsOut(raw, options.max_pings_out);
  if (s == NATS_OK) s = natsOptions_SetNoEcho(raw, !options.echo);
  if (s == NATS_OK) s = natsOptions_SetAllowReconnect(raw, r.enabled);
  if (s == NATS_OK) s = natsOptions_SetMaxReconnect(raw, r.max_attempts);
  if (s == NATS_OK) s = natsOptions_SetCustomReconnectDelay(raw, on_reconnect_delay, closure);
  if (s == NATS_OK) s = natsOptions_SetReconnectBufSize(raw, static_cast<int>(r.buffer_bytes));
  if (s == NATS_OK) s = natsOptions_SetDisconnectedCB(raw, on_disconnected, closure);
  if (s == NATS_OK) s = natsOptions_SetReconnectedCB(raw, on_reconnected, closure);
  if (s == NATS_OK) s = natsOptions_SetClosedCB(raw, on_closed, closure);
  if (s == NATS_OK) s = natsOptions_SetErrorHandler(raw, on_async_error, closure);
  if (s == NATS_OK && !options.user.empty()) {
    s = natsOptions_SetUserInfo(raw, options.user.c_str(), options.password.empty() ? nullptr : options.password.c_str());
  }
  if (s == NATS_OK && !options.nkey_public.empty()) {
    if (Result<std::string> seed = detail::read_user_seed_file(options.nkey_seed_file); !seed) return seed.error();
    events->nkey_seed_file = options.nkey_seed_file;
    s = natsOptions_SetNKey(raw, options.nkey_public.c_str(), detail::sign_server_nonce, closure);
  }
  if (s != NATS_OK) return detail::nats_error(s, url_s, "set connection options");
  if (Status t = set_tls(raw, options.tls); !t) return t.error();

  natsConnection* nc = nullptr;
  for (int attempt = 1;; ++attempt) {
    const int refused_before = events->zero_signatures.load();
    s = natsConnection_Connect(&nc, raw);
    // A nonce whose signature libnats cannot send (nkey_login.cpp): again, with a fresh nonce.
    if (s == NATS_OK || events->zero_signatures.load() == refused_before || attempt == kNkeyLoginAttempts) break;
  }
  if (s == NATS_CONNECTION_AUTH_FAILED) {
    const std::string who = !options.user.empty()          ? "user \"" + options.user + "\""
                            : !options.nkey_public.empty() ? "nkey " + options.nkey_public
                                                           : "no credentials given";
    return detail::nats_error(s, url_s, "connect: the server refused the credentials (" + who + ")");
  }
  if (s != NATS_OK) {
    // A failed first connect posts no callbacks (libnats 3.4), so `events` may go now.
    Error e = detail::nats_error(s, url_s, "connect (timeout " + std::to_string(options.connect_timeout.count()) + " ms)");
    return e;
  }
  events->library_ref = events;  // released by on_closed
  auto impl = std::make_unique<Impl>();
  impl->nc = nc;
  impl->url = url_s;
  impl->events = std::move(events);
  return Client(std::move(impl));
}

Client::Client(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;
Client::~Client() = default;

bool Client::connected() const { return impl_ && natsConnection_Status(impl_->nc) == NATS_CONN_STATUS_CONNECTED; }

std::string Client::connected_url() const { return impl_ ? connected_url_of(impl_->nc) : std::string(); }

Status Client::publish(std::string_view subject, std::span<const std::uint8_t> data) {
  if (!is_valid_subject(subject, SubjectUse::kPublish)) {
    return Error(ErrorKind::kInvalid, printable_subject(subject), "", "not a valid subject to publish on (tokens of printable bytes, no wildcards)");
  }
  if (data.size() > static_cast<std::size_t>(INT_MAX)) {
    return Error(ErrorKind::kTooLarge, std::string(subject), "", std::to_string(data.size()) + " bytes do not fit a NATS message");
  }
  const std::string subj(subject);
  const natsStatus s = natsConnection_Publish(impl_->nc, subj.c_str(), data.data(), static_cast<int>(data.size()));
  if (s != NATS_OK) return detail::nats_error(s, subj, "publish " + std::to_string(data.size()) + " bytes");
  return Ok{};
}

Status Client::flush(std::chrono::milliseconds timeout) {
  const natsStatus s = natsConnection_FlushTimeout(impl_->nc, detail::to_nats_ms(timeout));
  if (s != NATS_OK) return detail::nats_error(s, impl_->url, "flush (timeout " + std::to_string(timeout.count()) + " ms)");
  return Ok{};
}

Result<Subscription> Client::subscribe(std::string_view pattern, MessageHandler handler, const SubscribeOptions& options) {
  const std::string p(pattern);
  return subscribe(std::span<const std::string>(&p, 1), std::move(handler), options);
}

Result<Subscription> Client::subscribe(std::span<const std::string> patterns, MessageHandler handler, const SubscribeOptions& options) {
  if (!handler) return Error(ErrorKind::kInvalid, "subscribe", "handler", "empty callback");
  DeliveryHandler deliver = [cb = std::move(handler)](natsConnection*, const MessageView& m, SubscriptionCounters& c) {
    c.delivered.fetch_add(1, std::memory_order_relaxed);
    cb(m);
  };
  return detail::SubscriptionFactory::make(impl_->nc, patterns, std::move(deliver), options);
}

Result<std::vector<std::uint8_t>> Client::request(std::string_view subject, std::span<const std::uint8_t> data, std::chrono::milliseconds timeout) {
  if (!is_valid_subject(subject, SubjectUse::kPublish)) {
    return Error(ErrorKind::kInvalid, printable_subject(subject), "", "not a valid subject to send a request to");
  }
  if (data.size() > static_cast<std::size_t>(INT_MAX)) return Error(ErrorKind::kTooLarge, std::string(subject), "", "request too large");
  const std::string subj(subject);
  natsMsg* reply = nullptr;
  const natsStatus s =
      natsConnection_Request(&reply, impl_->nc, subj.c_str(), data.data(), static_cast<int>(data.size()), detail::to_nats_ms(timeout));
  if (s == NATS_NO_RESPONDERS) return Error(ErrorKind::kIo, subj, "", "request: no responder is subscribed to this subject");
  if (s == NATS_TIMEOUT) return Error(ErrorKind::kIo, subj, "", "request: no reply within " + std::to_string(timeout.count()) + " ms");
  if (s != NATS_OK) return detail::nats_error(s, subj, "request");
  std::unique_ptr<natsMsg, decltype(&natsMsg_Destroy)> owned(reply, &natsMsg_Destroy);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(natsMsg_GetData(reply));
  const int len = natsMsg_GetDataLength(reply);
  return std::vector<std::uint8_t>(bytes, bytes + (len > 0 ? len : 0));
}

Status Client::publish_request(std::string_view subject, std::string_view reply, std::span<const std::uint8_t> data) {
  if (!is_valid_subject(subject, SubjectUse::kPublish)) {
    return Error(ErrorKind::kInvalid, printable_subject(subject), "", "not a valid subject to send a request to");
  }
  if (!is_valid_subject(reply, SubjectUse::kPublish)) {
    return Error(ErrorKind::kInvalid, printable_subject(subject), "reply", "\"" + printable_subject(reply) + "\" is not a valid reply subject");
  }
  if (data.size() > static_cast<std::size_t>(INT_MAX)) return Error(ErrorKind::kTooLarge, std::string(subject), "", "request too large");
  const std::string subj(subject), rep(reply);
  const natsStatus s = natsConnection_PublishRequest(impl_->nc, subj.c_str(), rep.c_str(), data.data(), static_cast<int>(data.size()));
  if (s != NATS_OK) return detail::nats_error(s, subj, "publish request " + std::to_string(data.size()) + " bytes");
  return Ok{};
}

Result<Subscription> Client::serve(std::string_view subject, Responder responder, const SubscribeOptions& options) {
  if (!responder) return Error(ErrorKind::kInvalid, "serve", "responder", "empty callback");
  DeliveryHandler deliver = [cb = std::move(responder), max = options.max_message_bytes, on_bad = options.on_malformed](
                                natsConnection* nc, const MessageView& m, SubscriptionCounters& c) {
    // Replies go only to inboxes: nats-server does not check a requester's right to the reply
    // subject it names, so an answer to `avateer.<room>.<user>.face` would let any requester
    // publish (amplified) on someone else's channel.
    const char* problem = m.reply.empty()                   ? "a request without a reply subject"
                          : !m.reply.starts_with("_INBOX.") ? "a reply subject outside _INBOX."
                          : m.data.size() > max             ? "a request above max_message_bytes"
                                                            : nullptr;
    if (problem != nullptr) {
      c.malformed.fetch_add(1, std::memory_order_relaxed);
      if (on_bad) on_bad(Error(m.data.size() > max ? ErrorKind::kTooLarge : ErrorKind::kInvalid, printable_subject(m.subject), "", problem));
      return;
    }
    c.delivered.fetch_add(1, std::memory_order_relaxed);
    const std::vector<std::uint8_t> answer = cb(m);
    const std::string reply(m.reply);
    // A failed reply (connection lost, too large) leaves the requester to time out.
    (void)natsConnection_Publish(nc, reply.c_str(), answer.data(), static_cast<int>(answer.size()));
  };
  const std::string p(subject);
  return detail::SubscriptionFactory::make(impl_->nc, std::span<const std::string>(&p, 1), std::move(deliver), options);
}

}  // namespace avateer::net
