// avateer/net/security.h — who may connect to a nats-server, and what each user may do there.
//
// An `AuthConfig` lists the users of a server (a password or an nkey each) and the rooms granted
// to each, and optionally the server's TLS files. format_nats_auth_config() turns it into the
// nats-server configuration text (an `authorization` block and a `tls` block), which
// LocalServerOptions::extra_config takes (server.h) or which goes into a hand-run server's config.
//
// What a user `u` granted rooms R may do (permissions_for()):
//   publish     avateer.<r>.u.>             its own channels (body, face, texture, announce) —
//                                           another user's channel is refused by the server
//               avateer.<r>._who            presence requests (presence.h's who())
//               avateer.<r>.*._asset.>      asset requests to any user of the room (assets.h)
//               replies                     `allow_responses: true`: one reply to each request it
//                                           received (who answers, asset chunks); no other
//                                           publish to `_INBOX.>`, so a user cannot forge
//                                           replies to requests it never saw
//   subscribe   avateer.<r>.*.*             every channel of the room, or chosen users or streams
//               avateer.<r>._who            to answer presence requests (Announcer)
//               avateer.<r>.u._asset.>      to serve its own assets (AssetServer) — not others'
//               _INBOX.>                    replies to its own requests (who(), fetch_asset())
// for every r in R; nothing else (a subscription to another room, or to `avateer.<r>.>`, is
// refused). "Refused" means: the server drops the message, so no subscriber receives it, and
// tells the client, whose ClientOptions::on_event gets a kError event whose `what` contains
// `Permissions Violation for Publish to "<subject>"` (or `... for Subscription to ...`); the
// connection stays up.
// Known limit: any user may subscribe to `_INBOX.>` and so could read replies meant for others
// (announces, asset bytes of its rooms and of other rooms). Closing it needs per-user inbox
// prefixes (libnats's natsOptions_SetCustomInboxPrefix, and who()'s own inbox) — not done yet.
//
//   AuthConfig auth;
//   auth.users.push_back({.user = "alice", .password = "s3cret", .rooms = {"lab"}});
//   auth.users.push_back({.user = "bob", .nkey_public = "UAJB65...", .rooms = {"lab", "stage"}});
//   auth.tls = TlsFiles{.cert_file = "server.pem", .key_file = "server.key"};
//   Result<std::string> conf = format_nats_auth_config(auth);
//   if (!conf) return fail(conf.error());          // "AuthConfig: users[1].rooms[0]: ..."
//   LocalServerOptions o;
//   o.extra_config = *conf;
//   // clients: ClientOptions::user / password, or nkey_public / nkey_seed_file, and tls (client.h)
//
// Everything here is a pure function of its arguments (no files are read, no network); thread-safe.
// Failures return an Error of kind kInvalid whose source is "AuthConfig" (or "permissions") and
// whose field names the entry ("users[2].password", "tls.key_file", ...). Error messages never
// quote a password.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::net {

// The longest password or user name is_safe_nats_credential() accepts.
inline constexpr std::size_t kMaxCredentialBytes = 256;

// Whether `s` can be sent as a NATS user name or password by libnats 3.4: 1..kMaxCredentialBytes
// bytes of printable ASCII (0x20..0x7e) other than '"' and '\'. libnats writes both into its JSON
// CONNECT message without escaping, so a quote or a backslash breaks the handshake, and control
// or non-ASCII bytes would not survive the server's JSON decoding; such credentials are refused
// here and by Client::connect rather than failing obscurely at the server.
bool is_safe_nats_credential(std::string_view s);

// Whether `s` is a user nkey's public key: 56 characters of base32 ([A-Z2-7]) starting with 'U',
// whose CRC-16 checks (so a mistyped key is caught here, not by a refused login).
bool is_valid_user_nkey(std::string_view s);

// Whether `s` is a user nkey's seed, its private key: 58 characters of base32 starting with "SU",
// whose CRC-16 checks.
bool is_valid_user_seed(std::string_view s);

// The user seed in the text of a seed file (ClientOptions::nkey_seed_file): the first word,
// between whitespace, that is_valid_user_seed() — a file holding just the seed, or a NATS .creds
// file, whose seed block holds one. kInvalid, field "nkey_seed_file", naming `source` and never
// quoting the text, when there is none.
Result<std::string> find_user_seed(std::string_view file_text, const std::string& source);

// One user of the server.
struct UserGrant {
  // The user's channel name (1-64 of [A-Za-z0-9_-]): the `<user>` token it may publish under,
  // and its login name with a password.
  std::string user;
  // Log in with user + password: is_safe_nats_credential(). A password that looks like a bcrypt
  // hash ("$2a$11$...") is taken by nats-server as that hash: the client then sends the plain
  // password it was made from, and the config holds no plain text.
  std::string password;
  // ...or with an nkey (a signature of the server's nonce made with the user's seed): the public
  // key "U..." (is_valid_user_nkey()). Exactly one of password and nkey_public is set.
  std::string nkey_public;
  // The rooms this user may publish and subscribe in (at least one; duplicates are ignored).
  std::vector<std::string> rooms;
  bool operator==(const UserGrant&) const = default;
};

// The server's TLS files (PEM). With a `tls` block every client must use TLS.
struct TlsFiles {
  std::filesystem::path cert_file;  // the server's certificate chain
  std::filesystem::path key_file;   // its private key
  // CAs that client certificates must chain to; required when verify_clients is set.
  std::filesystem::path ca_file;
  // Require every client to present a certificate signed by ca_file (ClientTlsOptions::cert_file).
  bool verify_clients = false;
  // How long the server waits for a client's TLS handshake (nats-server's default is 0.5 s).
  std::chrono::milliseconds handshake_timeout{2000};
  bool operator==(const TlsFiles&) const = default;
};

struct AuthConfig {
  // Every user that may connect. Empty only together with tls: then anyone may connect over TLS
  // with no permissions checked.
  std::vector<UserGrant> users;
  std::optional<TlsFiles> tls;
  bool operator==(const AuthConfig&) const = default;
};

// The subjects one user may publish to and subscribe to (as listed at the top of this file), in
// that order, room by room.
struct SubjectPermissions {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  bool operator==(const SubjectPermissions&) const = default;
};

// The allow lists of `user` granted `rooms`. Fails (kInvalid, source "permissions") on an invalid
// user ("user") or room name ("rooms[i]"), or when no room is given ("rooms": an empty allow list
// would mean "everything" to nats-server).
Result<SubjectPermissions> permissions_for(std::string_view user, const std::vector<std::string>& rooms);

// Checks `config` as format_nats_auth_config() does.
Status validate_auth_config(const AuthConfig& config);

// The nats-server config text for `config`: an `authorization { users = [...] }` block (one
// entry per user, with `user`/`password` or `nkey`, and `permissions` from permissions_for() with
// `allow_responses: true`) and a `tls { ... }` block when config.tls is set. Every string is
// quoted with quote_nats_config_string(). Fails (kInvalid, source "AuthConfig") when:
// a user name is invalid or repeated ("users[i].user"); a user has neither or both of password and
// nkey_public, or an unsafe password ("users[i].password"; the password is not quoted); an nkey is
// malformed or repeated ("users[i].nkey_public"); a user has no rooms or an invalid one
// ("users[i].rooms" / "users[i].rooms[j]"); users is empty without tls ("users"); a TLS file is
// missing ("tls.cert_file", "tls.key_file", "tls.ca_file" when verify_clients) or
// handshake_timeout <= 0 ("tls.handshake_timeout"). The files themselves are not read here:
// nats-server refuses unreadable ones at start-up.
Result<std::string> format_nats_auth_config(const AuthConfig& config);

// `s` as a double-quoted nats-server config string: '"' and '\' escaped with a backslash, tab,
// newline and carriage return as \t \n \r, every other byte outside 0x20..0x7e as \xNN; nothing
// else is special inside double quotes (no `$variable` expansion, no comments). Total: any bytes
// can be quoted.
std::string quote_nats_config_string(std::string_view s);

}  // namespace avateer::net
