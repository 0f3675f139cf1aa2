// Security: the config text and permissions (pure), then a real nats-server started with them —
// passwords, an nkey, refused publishes and subscriptions, presence and assets under permissions,
// and TLS with certificates made by the openssl command line at test time.
#include "avateer/net/security.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "avateer/net/assets.h"
#include "avateer/net/presence.h"
#include "net_fixture.h"

namespace avateer::net {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Inbox;
using testing::wait_until;

// A fixed user nkey pair, test data only: the seed of an Ed25519 key made with `openssl genpkey
// -algorithm ed25519`, encoded as nkeys do (prefix, base32, CRC-16).
constexpr const char* kCarolSeed = "SUABULS4TTE5PQ6QRWCLL2DBBKT26Q5RLPWMS327G5NATBAIBPMJR23EJE";
constexpr const char* kCarolNkey = "UAJB65ISHSDUUJU7FCZJUPDOBTGULPFXNZVBHAND4562EIWPPZ4WTJRE";
// The public key of another pair, made the same way (its seed was not kept).
constexpr const char* kOtherNkey = "UBGDOUGWOKB7X5KJS2NZEWHB6OA36KMNPG6DJRNVWBWTMRL7QH65OVQK";
// Every character that is special to the nats-server config syntax outside double quotes.
constexpr const char* kAlicePassword = "p'a $x #y{},;=:[]/ //z";

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

// A fresh folder under the temp folder, removed with its contents.
struct ScratchDir {
  fs::path path;
  explicit ScratchDir(const std::string& name = "") {
    std::string templ = (fs::temp_directory_path() / "avateer-sec-XXXXXX").string();
    if (::mkdtemp(templ.data()) != nullptr) path = fs::path(templ) / name;
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(name_parent(), ec);
  }
  fs::path name_parent() const { return path.filename().empty() ? path : path.parent_path(); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path / name;
    std::ofstream(p) << text;
    fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
    return p;
  }
};

// Events of one client, filled on libnats's event thread.
struct Events {
  Inbox<ConnectionEvent> inbox;
  std::function<void(const ConnectionEvent&)> sink() {
    return [this](const ConnectionEvent& e) { inbox.push(e); };
  }
  bool has_error(const std::string& part) const {
    for (const ConnectionEvent& e : inbox.snapshot()) {
      if (e.kind == ConnectionEventKind::kError && e.what.find(part) != std::string::npos) return true;
    }
    return false;
  }
  std::size_t errors() const {
    std::size_t n = 0;
    for (const ConnectionEvent& e : inbox.snapshot()) n += e.kind == ConnectionEventKind::kError;
    return n;
  }
};

schema::ChannelAnnounce announce_of(std::string room, std::string user) {
  schema::ChannelAnnounce a;
  a.room = std::move(room);
  a.user = std::move(user);
  a.streams = {schema::StreamKind::kBody};
  a.announce_period_ms = 200;
  return a;
}

// --- Pure: permissions, validation, quoting.

TEST(SecurityConfig, PermissionsAreTheUsersOwnChannelsAndItsRooms) {
  auto p = permissions_for("alice", {"lab", "stage", "lab"});
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_EQ(p->publish, (std::vector<std::string>{"avateer.lab.alice.>", "avateer.lab._who", "avateer.lab.*._asset.>", "avateer.stage.alice.>",
                                                  "avateer.stage._who", "avateer.stage.*._asset.>"}));
  EXPECT_EQ(p->subscribe, (std::vector<std::string>{"avateer.lab.*.*", "avateer.lab._who", "avateer.lab.alice._asset.>", "avateer.stage.*.*",
                                                    "avateer.stage._who", "avateer.stage.alice._asset.>", "_INBOX.>"}));
  EXPECT_EQ(permissions_for("al.ice", {"lab"}).error().field(), "user");
  EXPECT_EQ(permissions_for("alice", {}).error().field(), "rooms");
  EXPECT_EQ(permissions_for("alice", {"lab", "a>"}).error().field(), "rooms[1]");
}

TEST(SecurityConfig, InvalidConfigsNameTheFieldAndNeverThePassword) {
  const auto field_of = [](const AuthConfig& c) {
    auto r = format_nats_auth_config(c);
    EXPECT_FALSE(r);
    if (r) return std::string("(accepted)");
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(r.error().message().find("se\"cret"), std::string::npos) << r.error().message();
    return r.error().field();
  };
  const UserGrant alice{.user = "alice", .password = "pw", .rooms = {"lab"}};
  EXPECT_EQ(field_of({}), "users");
  EXPECT_EQ(field_of({.users = {alice, alice}}), "users[1].user");
  EXPECT_EQ(field_of({.users = {{.user = "a b", .password = "pw", .rooms = {"lab"}}}}), "users[0].user");
  EXPECT_EQ(field_of({.users = {{.user = "alice", .rooms = {"lab"}}}}), "users[0].password");
  EXPECT_EQ(field_of({.users = {{.user = "alice", .password = "pw", .nkey_public = kCarolNkey, .rooms = {"lab"}}}}), "users[0].password");
  EXPECT_EQ(field_of({.users = {{.user = "alice", .password = "se\"cret", .rooms = {"lab"}}}}), "users[0].password");
  EXPECT_EQ(field_of({.users = {{.user = "alice", .password = "tab\there", .rooms = {"lab"}}}}), "users[0].password");
  std::string typo = kCarolNkey;
  typo[10] = typo[10] == 'A' ? 'B' : 'A';
  EXPECT_EQ(field_of({.users = {{.user = "carol", .nkey_public = typo, .rooms = {"lab"}}}}), "users[0].nkey_public");
  EXPECT_EQ(field_of({.users = {alice, {.user = "bob", .password = "pw", .rooms = {}}}}), "users[1].rooms");
  EXPECT_EQ(field_of({.users = {{.user = "alice", .password = "pw", .rooms = {"lab", "la b"}}}}), "users[0].rooms[1]");
  EXPECT_EQ(field_of({.users = {alice}, .tls = TlsFiles{.key_file = "k"}}), "tls.cert_file");
  EXPECT_EQ(field_of({.users = {alice}, .tls = TlsFiles{.cert_file = "c", .key_file = "k", .verify_clients = true}}), "tls.ca_file");
  EXPECT_TRUE(format_nats_auth_config({.tls = TlsFiles{.cert_file = "c", .key_file = "k"}}));  // TLS without users
}

TEST(SecurityConfig, CredentialsAndNkeysAreChecked) {
  EXPECT_TRUE(is_safe_nats_credential(kAlicePassword));
  EXPECT_TRUE(is_safe_nats_credential("$2a$11$abcdefghijklmnopqrstuv"));  // a bcrypt hash is a fine config value
  EXPECT_FALSE(is_safe_nats_credential(""));
  EXPECT_FALSE(is_safe_nats_credential("a\"b"));
  EXPECT_FALSE(is_safe_nats_credential("a\\b"));
  EXPECT_FALSE(is_safe_nats_credential("caf\xc3\xa9"));
  EXPECT_FALSE(is_safe_nats_credential(std::string(kMaxCredentialBytes + 1, 'a')));
  EXPECT_TRUE(is_valid_user_nkey(kCarolNkey));
  EXPECT_FALSE(is_valid_user_nkey(kCarolSeed));                           // a seed is not a public key
  EXPECT_FALSE(is_valid_user_nkey(std::string("N") + (kCarolNkey + 1)));  // another key type
  EXPECT_FALSE(is_valid_user_nkey(std::string(kCarolNkey).substr(0, 55)));
  EXPECT_TRUE(is_valid_user_seed(kCarolSeed));
  EXPECT_FALSE(is_valid_user_seed(kCarolNkey));  // a public key is not a seed
  std::string seed_typo = kCarolSeed;
  seed_typo[30] = seed_typo[30] == 'A' ? 'B' : 'A';
  EXPECT_FALSE(is_valid_user_seed(seed_typo));
  EXPECT_FALSE(is_valid_user_seed(std::string(kCarolSeed) + "A"));
  // A seed file: the seed alone, or a NATS .creds file (a JWT block, then the seed block).
  EXPECT_EQ(find_user_seed(std::string("  ") + kCarolSeed + "\r\n", "carol.nk").value(), kCarolSeed);
  const std::string creds =
      std::string("-----BEGIN NATS USER JWT-----\neyJ0eXAiOiJKV1QiLCJhbGciOiJlZDI1NTE5LW5rZXkifQ.e30.sig\n------END NATS USER JWT------\n\n") +
      "************************* IMPORTANT *************************\n\n-----BEGIN USER NKEY SEED-----\n" + kCarolSeed +
      "\n------END USER NKEY SEED------\n";
  EXPECT_EQ(find_user_seed(creds, "carol.creds").value(), kCarolSeed);
  auto none = find_user_seed(seed_typo + "\n" + kCarolNkey, "carol.nk");
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(none.error().field(), "nkey_seed_file");
  EXPECT_NE(none.error().message().find("carol.nk"), std::string::npos);
  EXPECT_EQ(none.error().message().find(seed_typo), std::string::npos) << none.error().message();
  // ClientOptions checks the same rules before connecting (kInvalid, the field named).
  EXPECT_EQ(Client::connect("nats://127.0.0.1:1", {.user = "alice", .password = "a\"b"}).error().field(), "password");
  EXPECT_EQ(Client::connect("nats://127.0.0.1:1", {.password = "pw"}).error().field(), "user");
  EXPECT_EQ(Client::connect("nats://127.0.0.1:1", {.nkey_public = kCarolNkey}).error().field(), "nkey_seed_file");
  EXPECT_EQ(Client::connect("nats://127.0.0.1:1", {.tls = {.ca_file = "ca.pem"}}).error().field(), "tls.enabled");
  EXPECT_EQ(Client::connect("nats://127.0.0.1:1", {.tls = {.enabled = true, .cert_file = "c.pem"}}).error().field(), "tls.key_file");
}

TEST(SecurityConfig, QuotingEscapesWhatTheConfigSyntaxWouldInterpret) {
  EXPECT_EQ(quote_nats_config_string("plain $x #y"), "\"plain $x #y\"");
  EXPECT_EQ(quote_nats_config_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(quote_nats_config_string("t\tn\nr\r"), "\"t\\tn\\nr\\r\"");
  EXPECT_EQ(quote_nats_config_string(std::string("\x01\x7f\xc3\xa9\0", 5)), "\"\\x01\\x7f\\xc3\\xa9\\x00\"");
  auto conf = format_nats_auth_config({.users = {{.user = "carol", .nkey_public = kCarolNkey, .rooms = {"lab"}}}});
  ASSERT_TRUE(conf);
  EXPECT_NE(conf->find("nkey: \"" + std::string(kCarolNkey) + "\""), std::string::npos) << *conf;
  EXPECT_NE(conf->find("allow_responses: true"), std::string::npos);
  EXPECT_EQ(conf->find("password"), std::string::npos);
}

// --- A real nats-server with four users: alice, bob, carol (an nkey) in "lab"; olga in "other".

class Secured : public ::testing::Test {
 protected:
  void SetUp() override {
    AuthConfig auth;
    auth.users = {{.user = "alice", .password = kAlicePassword, .rooms = {"lab"}},
                  {.user = "bob", .password = "bob-pw", .rooms = {"lab"}},
                  {.user = "carol", .nkey_public = kCarolNkey, .rooms = {"lab"}},
                  {.user = "olga", .password = "olga-pw", .rooms = {"other"}}};
    auto conf = format_nats_auth_config(auth);
    ASSERT_TRUE(conf) << conf.error().message();
    LocalServerOptions o = testing::server_options();
    o.extra_config = *conf;
    auto s = LocalServer::start(o);
    ASSERT_TRUE(s) << s.error().message();
    server_.emplace(std::move(s).value());
    ASSERT_NO_FATAL_FAILURE(connect(alice_, {.name = "alice", .user = "alice", .password = kAlicePassword, .on_event = alice_events_.sink()}));
    ASSERT_NO_FATAL_FAILURE(connect(bob_, {.name = "bob", .user = "bob", .password = "bob-pw", .on_event = bob_events_.sink()}));
    const fs::path seed = scratch_.write("carol.nk", std::string(kCarolSeed) + "\n");
    ASSERT_NO_FATAL_FAILURE(connect(carol_, {.name = "carol", .nkey_public = kCarolNkey, .nkey_seed_file = seed, .on_event = carol_events_.sink()}));
    ASSERT_NO_FATAL_FAILURE(connect(olga_, {.name = "olga", .user = "olga", .password = "olga-pw"}));
  }

  void connect(std::optional<Client>& into, const ClientOptions& o) {
    auto c = Client::connect(server_->url(), o);
    ASSERT_TRUE(c) << o.name << ": " << c.error().message();
    into.emplace(std::move(c).value());
  }

  // The subjects a client's raw subscription receives.
  static Result<Subscription> collect(Client& c, const std::string& pattern, Inbox<std::string>& into) {
    return c.subscribe(pattern, [&into](const MessageView& m) { into.push(std::string(m.subject)); });
  }

  ScratchDir scratch_;
  Events alice_events_, bob_events_, carol_events_;  // before the clients: they outlive them
  std::optional<LocalServer> server_;
  std::optional<Client> alice_, bob_, carol_, olga_;
};

TEST_F(Secured, OwnChannelReachesTheRoom) {
  Inbox<std::string> got;
  auto sub = collect(*bob_, "avateer.lab.*.*", got);
  ASSERT_TRUE(sub);
  ASSERT_TRUE(bob_->flush(2s));
  ASSERT_TRUE(alice_->publish("avateer.lab.alice.body", bytes_of("frame")));
  ASSERT_TRUE(alice_->flush(2s));
  ASSERT_TRUE(wait_until([&] { return got.size() == 1; }));
  EXPECT_EQ(got.snapshot()[0], "avateer.lab.alice.body");
  EXPECT_EQ(alice_events_.errors(), 0u);
  EXPECT_EQ(bob_events_.errors(), 0u);
}

// The acceptance test: a publish on another user's channel is refused — reported to the
// publisher, and delivered to no one.
TEST_F(Secured, PublishOnAnotherUsersChannelIsRefused) {
  Inbox<std::string> got;
  auto sub = collect(*bob_, "avateer.lab.*.*", got);
  ASSERT_TRUE(sub);
  ASSERT_TRUE(bob_->flush(2s));
  ASSERT_TRUE(alice_->publish("avateer.lab.bob.body", bytes_of("forged")));  // accepted locally: libnats cannot know
  ASSERT_TRUE(alice_->flush(2s));
  EXPECT_TRUE(wait_until([&] { return alice_events_.has_error("Permissions Violation for Publish to \"avateer.lab.bob.body\""); }, 2s));
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(got.size(), 0u);
  EXPECT_TRUE(alice_->connected());                                          // a violation does not drop the connection
  ASSERT_TRUE(alice_->publish("avateer.lab.alice.body", bytes_of("mine")));  // and the next own publish goes through
  ASSERT_TRUE(alice_->flush(2s));
  ASSERT_TRUE(wait_until([&] { return got.size() == 1; }));
  EXPECT_EQ(got.snapshot(), std::vector<std::string>{"avateer.lab.alice.body"});
  // The same for a room alice is not granted, and for the typed API.
  schema::ChannelAnnounce a = announce_of("other", "alice");
  ASSERT_TRUE(alice_->publish_announce(a));
  ASSERT_TRUE(alice_->flush(2s));
  EXPECT_TRUE(wait_until([&] { return alice_events_.has_error("Publish to \"avateer.other.alice.announce\""); }, 2s));
}

TEST_F(Secured, WrongCredentialsFailToConnect) {
  auto wrong = Client::connect(server_->url(), {.user = "bob", .password = "not-bobs", .connect_timeout = 1000ms});
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().kind(), ErrorKind::kIo);
  EXPECT_NE(wrong.error().what().find("refused the credentials (user \"bob\")"), std::string::npos) << wrong.error().message();
  EXPECT_EQ(wrong.error().message().find("not-bobs"), std::string::npos);
  auto none = Client::connect(server_->url(), {.connect_timeout = 1000ms});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().kind(), ErrorKind::kIo);
  EXPECT_NE(none.error().what().find("refused the credentials"), std::string::npos) << none.error().message();
  // An nkey whose seed does not belong to it: the server checks the nonce's signature.
  // (kOtherNkey is no user of this server; claiming carol's key with it fails the same way.)
  const fs::path seed = scratch_.write("carol.nk", std::string(kCarolSeed) + "\n");
  auto alien = Client::connect(server_->url(), {.nkey_public = kOtherNkey, .nkey_seed_file = seed, .connect_timeout = 1000ms});
  ASSERT_FALSE(alien);
  EXPECT_EQ(alien.error().kind(), ErrorKind::kIo);
  EXPECT_NE(alien.error().what().find("refused the credentials"), std::string::npos) << alien.error().message();
}

TEST_F(Secured, SubscriptionOutsideGrantedRoomsIsRefused) {
  Inbox<std::string> got;
  auto other = collect(*carol_, "avateer.other.*.*", got);
  ASSERT_TRUE(other);  // libnats accepts it; the server refuses it asynchronously
  ASSERT_TRUE(carol_->flush(2s));
  EXPECT_TRUE(wait_until([&] { return carol_events_.has_error("Permissions Violation for Subscription to \"avateer.other.*.*\""); }, 2s));
  // Nor may a room member subscribe beyond the room's channels (here: every asset request).
  auto wide = collect(*carol_, "avateer.lab.>", got);
  ASSERT_TRUE(wide);
  ASSERT_TRUE(carol_->flush(2s));
  EXPECT_TRUE(wait_until([&] { return carol_events_.has_error("Subscription to \"avateer.lab.>\""); }, 2s));
  ASSERT_TRUE(olga_->publish("avateer.other.olga.body", bytes_of("for the other room")));
  ASSERT_TRUE(olga_->publish("avateer.lab.alice._asset.x", bytes_of("AVQ1\0\0\0\0")));  // olga is not in lab: refused too
  ASSERT_TRUE(olga_->flush(2s));
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(got.size(), 0u);
  // Carol's nkey login works, and so does a subscription inside her room.
  Inbox<std::string> lab;
  auto inside = collect(*carol_, "avateer.lab.*.face", lab);
  ASSERT_TRUE(inside);
  ASSERT_TRUE(carol_->flush(2s));
  ASSERT_TRUE(alice_->publish("avateer.lab.alice.face", bytes_of("f")));
  ASSERT_TRUE(alice_->flush(2s));
  ASSERT_TRUE(wait_until([&] { return lab.size() == 1; }));
  EXPECT_EQ(carol_events_.errors(), 2u);
}

TEST_F(Secured, PresenceAndAssetFetchWorkUnderPermissions) {
  auto assets = AssetServer::start(*alice_, "lab", "alice");
  ASSERT_TRUE(assets) << assets.error().message();
  std::vector<std::uint8_t> bytes(300'000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 7);
  auto info = assets->add("alice_face.v1", "template", bytes);
  ASSERT_TRUE(info) << info.error().message();
  schema::ChannelAnnounce a = announce_of("lab", "alice");
  a.assets = {*info};
  auto announcer = Announcer::start(*alice_, a);
  ASSERT_TRUE(announcer) << announcer.error().message();
  ASSERT_TRUE(alice_->flush(2s));

  auto room = who(*bob_, "lab", 300ms);  // bob asks the room; alice answers to bob's inbox
  ASSERT_TRUE(room) << room.error().message();
  ASSERT_EQ(room->announces.size(), 1u);
  EXPECT_EQ(room->announces[0].user, "alice");
  ASSERT_EQ(room->announces[0].assets.size(), 1u);
  auto fetched = fetch_asset(*bob_, "lab", "alice", room->announces[0].assets[0], 5s);  // two chunks, two replies
  ASSERT_TRUE(fetched) << fetched.error().message();
  EXPECT_TRUE(*fetched == bytes);
  EXPECT_EQ(announcer->stats().who_answered, 1u);
  EXPECT_EQ(alice_events_.errors(), 0u);
  EXPECT_EQ(bob_events_.errors(), 0u);
  // Olga (another room) can neither ask lab who is there nor fetch from it.
  auto outsider = who(*olga_, "lab", 200ms);
  ASSERT_TRUE(outsider);
  EXPECT_TRUE(outsider->announces.empty());
  EXPECT_FALSE(fetch_asset(*olga_, "lab", "alice", *info, 500ms));
}

// --- TLS, with a CA and a server certificate made by the openssl command line.

constexpr const char* kOpenssl = "/usr/bin/openssl";

std::string sh_quote(const fs::path& p) {
  std::string out = "'";
  for (char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// CA (ca.pem) and a server certificate for DNS:localhost and IP:127.0.0.1 signed by it
// (server.pem, server.key; also usable as a client certificate). Returns openssl's output on failure.
std::string make_certificates(const fs::path& dir) {
  const std::string d = sh_quote(dir);
  const std::string ec = " -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
  const std::string log = sh_quote(dir / "openssl.log");
  std::ofstream(dir / "ext.cnf") << "subjectAltName=DNS:localhost,IP:127.0.0.1\nextendedKeyUsage=serverAuth,clientAuth\n";
  const std::string steps[] = {
      std::string(kOpenssl) + " req -x509" + ec + " -keyout " + d + "/ca.key -out " + d + "/ca.pem -days 2 -subj /CN=avateer-test-ca",
      std::string(kOpenssl) + " req" + ec + " -keyout " + d + "/server.key -out " + d + "/server.csr -subj /CN=localhost",
      std::string(kOpenssl) + " x509 -req -in " + d + "/server.csr -CA " + d + "/ca.pem -CAkey " + d + "/ca.key -set_serial 2 -days 2 -out " + d +
          "/server.pem -extfile " + d + "/ext.cnf",
  };
  for (const std::string& step : steps) {
    if (std::system((step + " >>" + log + " 2>&1").c_str()) != 0) {
      std::ifstream in(dir / "openssl.log");
      return step + ": " + std::string(std::istreambuf_iterator<char>(in), {});
    }
  }
  return "";
}

TEST(SecureTransport, TlsConnectsWithTheCaAndRefusesPlainOrWrongName) {
  if (::access(kOpenssl, X_OK) != 0) GTEST_SKIP() << kOpenssl << " is missing: cannot make test certificates";
  ScratchDir scratch("tls \"dir\" $x");  // quoting of paths in the server config
  ASSERT_EQ(make_certificates(scratch.path), "");
  const fs::path& d = scratch.path;
  AuthConfig auth{.users = {{.user = "alice", .password = "pw", .rooms = {"lab"}}},
                  .tls = TlsFiles{.cert_file = d / "server.pem", .key_file = d / "server.key"}};
  auto conf = format_nats_auth_config(auth);
  ASSERT_TRUE(conf) << conf.error().message();
  LocalServerOptions o = testing::server_options();
  o.extra_config = *conf;
  auto server = LocalServer::start(o);
  ASSERT_TRUE(server) << server.error().message();

  const ClientTlsOptions tls{.enabled = true, .ca_file = d / "ca.pem", .hostname = "localhost"};
  auto c = Client::connect(server->url(), {.user = "alice", .password = "pw", .tls = tls});
  ASSERT_TRUE(c) << c.error().message();
  Inbox<std::string> got;
  auto sub = c->subscribe("avateer.lab.*.*", [&](const MessageView& m) { got.push(std::string(m.subject)); });
  ASSERT_TRUE(sub);
  ASSERT_TRUE(c->publish("avateer.lab.alice.body", bytes_of("over tls")));
  ASSERT_TRUE(c->flush(2s));
  EXPECT_TRUE(wait_until([&] { return got.size() == 1; }));

  auto plain = Client::connect(server->url(), {.user = "alice", .password = "pw", .connect_timeout = 1000ms});
  ASSERT_FALSE(plain);  // libnats tries TLS by itself, but cannot verify the test CA without ca_file
  EXPECT_EQ(plain.error().kind(), ErrorKind::kIo);
  ClientTlsOptions wrong_name = tls;
  wrong_name.hostname = "example.com";
  auto impostor = Client::connect(server->url(), {.user = "alice", .password = "pw", .tls = wrong_name, .connect_timeout = 1000ms});
  ASSERT_FALSE(impostor);
  EXPECT_NE(impostor.error().what().find("hostname mismatch"), std::string::npos) << impostor.error().message();
  ClientTlsOptions no_ca = tls;
  no_ca.ca_file = d / "missing.pem";
  auto missing = Client::connect(server->url(), {.user = "alice", .password = "pw", .tls = no_ca});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().what().find("tls.ca_file"), std::string::npos) << missing.error().message();
}

TEST(SecureTransport, VerifiedClientsNeedACertificate) {
  if (::access(kOpenssl, X_OK) != 0) GTEST_SKIP() << kOpenssl << " is missing: cannot make test certificates";
  ScratchDir scratch;
  ASSERT_EQ(make_certificates(scratch.path), "");
  const fs::path& d = scratch.path;
  auto conf = format_nats_auth_config(
      {.tls = TlsFiles{.cert_file = d / "server.pem", .key_file = d / "server.key", .ca_file = d / "ca.pem", .verify_clients = true}});
  ASSERT_TRUE(conf) << conf.error().message();
  LocalServerOptions o = testing::server_options();
  o.extra_config = *conf;
  auto server = LocalServer::start(o);
  ASSERT_TRUE(server) << server.error().message();
  const ClientTlsOptions anonymous{.enabled = true, .ca_file = d / "ca.pem"};
  EXPECT_FALSE(Client::connect(server->url(), {.tls = anonymous, .connect_timeout = 1000ms}));
  ClientTlsOptions with_cert = anonymous;
  with_cert.cert_file = d / "server.pem";
  with_cert.key_file = d / "server.key";
  auto c = Client::connect(server->url(), {.tls = with_cert});
  EXPECT_TRUE(c) << c.error().message();
}

}  // namespace
}  // namespace avateer::net
