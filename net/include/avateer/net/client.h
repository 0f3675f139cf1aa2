// avateer/net/client.h — a connection to a NATS server: publish, subscribe, request and reply.
//
// `Client` is avateer's only door to libnats. It publishes bytes or our wire messages
// (data_schema/wire.h, encoded here) on channel subjects (channel.h), and subscribes with
// callbacks that get raw messages or decoded, verified messages (subscription.h).
//
//   Result<Client> client = Client::connect(server.url(), {.name = "avateer-track"});
//   if (!client) return fail(client.error());       // "nats://127.0.0.1:4222: connect: ..."
//   Result<Subscription> sub = client->subscribe_face({"lab"}, [&](const Channel& ch, schema::FaceFrame f) {
//     use(ch.user, f);                               // on a libnats thread, see subscription.h
//   });
//   Status s = client->publish_body("lab", frame);   // subject avateer.lab.<frame.user>.body
//   (void)client->flush(std::chrono::milliseconds(500));
//
// Ownership: a Client owns one libnats connection; destroying it closes the connection (pending
// publishes are flushed for up to 0.5 s by libnats), stops every Subscription made from it, and
// waits for libnats's last connection event. Movable, not copyable; a moved-from Client may only
// be assigned to or destroyed.
//
// Threading (libnats 3.4): every member function may be called from any thread, concurrently
// (libnats locks the connection), except moving and destroying. Besides each subscription's
// delivery thread (subscription.h), libnats runs, per connection, a reader thread, a flusher
// thread and, while disconnected, a reconnect thread; and, per process, one thread that runs the
// connection events (ClientOptions::on_event) of every connection, in order.
// avateer never calls nats_Close(): libnats's process-wide threads live until the process exits.
//
// Failures are returned, never thrown or printed:
//   kIo        no server, connection refused, connect/flush/request timeout, connection closed,
//              no responder, reconnect buffer full, credentials refused, a TLS failure;
//   kInvalid   a bad URL, subject or option, or a message that fails encoding/validation;
//   kTooLarge  a payload above the server's max_payload.
// Each Error's source is the URL (connect) or the subject, and its what quotes libnats's reason.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/channel.h"
#include "avateer/net/subscription.h"

namespace avateer::net {

// How a Client gets back to its server after the connection drops. Subscriptions are restored
// by libnats on reconnection; publishes made while disconnected are buffered (buffer_bytes) and
// sent on reconnection.
struct ReconnectOptions {
  bool enabled = true;
  // Reconnect passes (each tries every server URL once) before the connection is closed for
  // good; -1: never give up.
  int max_attempts = -1;
  // Exponential backoff between passes: initial_delay * multiplier^(pass-1), at most max_delay,
  // plus a uniform random 0..jitter so that many clients do not reconnect in lock step.
  std::chrono::milliseconds initial_delay{100};
  double multiplier = 2.0;
  std::chrono::milliseconds max_delay{5000};
  std::chrono::milliseconds jitter{100};
  // Bytes of publishes held while disconnected; beyond this, publish() fails (kIo).
  std::size_t buffer_bytes = std::size_t{8} << 20;
};

// The backoff before reconnect pass `pass` (1-based), without jitter. Pure; for tests and tools.
std::chrono::milliseconds reconnect_delay(const ReconnectOptions& options, int pass);

enum class ConnectionEventKind {
  kDisconnected,  // the connection dropped; reconnection starts if enabled
  kReconnected,   // back on a server; subscriptions restored
  kClosed,        // closed for good (destroyed, or reconnection gave up); the last event
  kError,         // an asynchronous error, e.g. a slow consumer (see SubscriptionStats::dropped)
};
const char* to_string(ConnectionEventKind kind);  // "disconnected", "reconnected", "closed", "error"

struct ConnectionEvent {
  ConnectionEventKind kind = ConnectionEventKind::kError;
  std::string url;   // the server's URL when known
  std::string what;  // libnats's description (kError: the status; libnats 3.4 cannot safely say
                     // which subscription, so look for SubscriptionStats::dropped)
};

// TLS to the server (libnats over OpenSSL). A server with a `tls` block (security.h) accepts
// only TLS clients; libnats 3.4 also switches to TLS by itself when a server requires it, but then
// verifies the server against OpenSSL's default trust store only.
struct ClientTlsOptions {
  // Use TLS. The fields below need it set (kInvalid otherwise).
  bool enabled = false;
  // PEM CAs the server's certificate must chain to. Empty: OpenSSL's default trust store.
  std::filesystem::path ca_file;
  // This client's certificate chain and private key (PEM), for servers that verify clients
  // (TlsFiles::verify_clients). Both or neither.
  std::filesystem::path cert_file;
  std::filesystem::path key_file;
  // A DNS name the server's certificate must carry (e.g. "localhost"). Empty: the chain is
  // verified but not the name — libnats 3.4 does not check the URL's host by itself.
  std::string hostname;
};

struct ClientOptions {
  // The connection's name in the server's monitoring (e.g. "avateer-view"); empty: none.
  std::string name;
  // Credentials, for a server with an `authorization` block (security.h): either user and
  // password (is_safe_nats_credential(): libnats sends both unescaped), or an nkey — the public
  // key "U..." and a file holding its seed "SU..." (just the seed, or a NATS .creds file; it is
  // read at each connect and reconnect to sign the server's nonce, and never kept; keep it
  // owner-only). A seed file that cannot be read or holds no seed fails connect() at once (kIo or
  // kInvalid, field "nkey_seed_file"). Empty: no credentials. A refused login fails connect()
  // (kIo, "the server refused the credentials").
  std::string user;
  std::string password;
  std::string nkey_public;
  std::filesystem::path nkey_seed_file;
  ClientTlsOptions tls;
  // Per server and attempt: TCP connect plus the NATS handshake.
  std::chrono::milliseconds connect_timeout{2000};
  ReconnectOptions reconnect;
  // A PING after this much idle time; the connection counts as dead after max_pings_out
  // unanswered PINGs (a crashed server is usually noticed at once, by the socket closing).
  std::chrono::milliseconds ping_interval{5000};
  int max_pings_out = 2;
  // Whether this client receives its own publishes on subjects it subscribes to.
  bool echo = true;
  // Connection events, on libnats's process-wide event thread; must not throw and should be
  // quick. May be empty. A publish or subscription the server's permissions refuse arrives here
  // as kError with what = "Not Permitted: Permissions Violation for Publish to \"<subject>\""
  // (or "... for Subscription to ..."); the connection stays up, a refused Subscription stays
  // active but receives nothing. libnats keeps only the connection's last error text, so two
  // violations in quick succession may both be reported with the second's subject.
  std::function<void(const ConnectionEvent&)> on_event;
};

using MessageHandler = std::function<void(const MessageView& message)>;
using SkeletonHandler = std::function<void(const Channel& channel, schema::SkeletonFrame frame)>;
using FaceHandler = std::function<void(const Channel& channel, schema::FaceFrame frame)>;
using TextureHandler = std::function<void(const Channel& channel, schema::TextureFrame frame)>;
using AnnounceHandler = std::function<void(const Channel& channel, schema::ChannelAnnounce announce)>;
// Answers one request; the returned bytes are published to the request's reply subject.
using Responder = std::function<std::vector<std::uint8_t>(const MessageView& request)>;

class Client {
 public:
  // Connects to `url` ("nats://host:port", or a comma-separated list). Fails (kIo, source = url)
  // when no server accepts within options.connect_timeout per URL — a refused port fails at once.
  // Fails (kInvalid) on an empty URL or invalid options.
  static Result<Client> connect(std::string_view url, const ClientOptions& options = {});

  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;  // closes the connection this one held first
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  ~Client();

  // Whether the connection is up right now (false while reconnecting and after closing).
  bool connected() const;
  // The URL of the server currently connected to; empty when not connected.
  std::string connected_url() const;

  // --- Publishing. Asynchronous: a message is buffered and sent by libnats's flusher thread;
  // flush() waits until the server has everything sent so far.

  // Publishes `data` on a literal subject (is_valid_subject(subject, kPublish)).
  Status publish(std::string_view subject, std::span<const std::uint8_t> data);
  // Encode (validating) and publish on avateer.<room>.<frame.user>.<stream>.
  Status publish_body(std::string_view room, const schema::SkeletonFrame& frame);
  Status publish_face(std::string_view room, const schema::FaceFrame& frame, const schema::FaceEncodeOptions& encode = {});
  Status publish_texture(std::string_view room, const schema::TextureFrame& frame);
  // On avateer.<announce.room>.<announce.user>.announce.
  Status publish_announce(const schema::ChannelAnnounce& announce);

  // Waits until the server has processed everything published so far (a PING/PONG round
  // trip). Fails (kIo) after `timeout` or when disconnected.
  Status flush(std::chrono::milliseconds timeout);

  // --- Subscribing. The callback runs on libnats's delivery thread (subscription.h).

  // Raw messages on one subject or pattern ('*' and '>' wildcards), or on several.
  // Fails (kInvalid) on an invalid pattern, (kIo) when the connection is closed.
  Result<Subscription> subscribe(std::string_view pattern, MessageHandler handler, const SubscribeOptions& options = {});
  Result<Subscription> subscribe(std::span<const std::string> patterns, MessageHandler handler, const SubscribeOptions& options = {});

  // Decoded messages of one stream from the channels a filter selects (filter_subjects()).
  // Each payload is size-checked, verified and validated first; whatever fails is counted in
  // SubscriptionStats::malformed (and reported to options.on_malformed), never delivered.
  Result<Subscription> subscribe_body(const ChannelFilter& filter, SkeletonHandler handler, const SubscribeOptions& options = {});
  Result<Subscription> subscribe_face(const ChannelFilter& filter, FaceHandler handler, const SubscribeOptions& options = {});
  Result<Subscription> subscribe_texture(const ChannelFilter& filter, TextureHandler handler, const SubscribeOptions& options = {});
  Result<Subscription> subscribe_announce(const ChannelFilter& filter, AnnounceHandler handler, const SubscribeOptions& options = {});

  // --- Request and reply (minimal: presence and asset fetch build on it).

  // Publishes `data` on `subject` with a private reply subject and waits for the first reply.
  // Fails (kIo) when no responder is subscribed (reported by the server at once), or after
  // `timeout` without a reply.
  Result<std::vector<std::uint8_t>> request(std::string_view subject, std::span<const std::uint8_t> data, std::chrono::milliseconds timeout);
  // Publishes `data` on `subject` with `reply` as its reply subject (both literal subjects) and
  // returns at once: every responder answers on `reply`, so a caller subscribed there collects
  // all the replies, not just the first (presence.h's who()). Fails like publish().
  Status publish_request(std::string_view subject, std::string_view reply, std::span<const std::uint8_t> data);
  // Answers requests on `subject` (a pattern is allowed) with `responder`, on the delivery
  // thread. A message without a reply subject, or above options.max_message_bytes, is counted
  // malformed and not answered.
  Result<Subscription> serve(std::string_view subject, Responder responder, const SubscribeOptions& options = {});

  struct Impl;  // defined in net/src

 private:
  explicit Client(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avateer::net
