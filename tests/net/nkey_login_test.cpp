// Logging in with an nkey against a scripted stand-in for nats-server, which hands out nonces the
// test chooses: the first one's signature (with carol's seed) begins with a zero byte, which
// libnats 3.4 would send as no signature at all (nkey_login.cpp). The client must refuse it, come
// back on a fresh connection and sign the second nonce. Then the seed file's own errors.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "avateer/net/client.h"

namespace avateer::net {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCarolSeed = "SUABULS4TTE5PQ6QRWCLL2DBBKT26Q5RLPWMS327G5NATBAIBPMJR23EJE";
constexpr const char* kCarolNkey = "UAJB65ISHSDUUJU7FCZJUPDOBTGULPFXNZVBHAND4562EIWPPZ4WTJRE";
// Ed25519 signatures are deterministic: with carol's seed, this nonce's signature begins with 0x00
// (found by signing random nonces with nats_Sign); the second one's does not.
constexpr const char* kZeroSignatureNonce = "SQ8A9bRO-EZVLJk";
constexpr const char* kPlainNonce = "oIqzG2OU2N0VYH1";

// A one-port server speaking just enough NATS for a login: INFO with the next nonce, then it reads
// what the client sends and answers the first PING with PONG. Keeps every connection's bytes.
class ScriptedServer {
 public:
  explicit ScriptedServer(std::vector<std::string> nonces) : nonces_(std::move(nonces)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 8) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      return;
    }
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~ScriptedServer() {
    ::shutdown(fd_, SHUT_RDWR);
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  int port() const { return port_; }
  // The bytes of each connection that has ended, once `n` have (or after `limit`, fewer).
  std::vector<std::string> received(std::size_t n, std::chrono::seconds limit = std::chrono::seconds(10)) {
    std::unique_lock<std::mutex> lock(mu_);
    ended_.wait_for(lock, limit, [&] { return received_.size() >= n; });
    return received_;
  }

 private:
  void serve() {
    for (const std::string& nonce : nonces_) {
      const int c = ::accept(fd_, nullptr, nullptr);
      if (c < 0) return;
      const std::string info =
          "INFO {\"server_id\":\"scripted\",\"version\":\"2.9.10\",\"proto\":1,\"host\":\"127.0.0.1\",\"port\":" + std::to_string(port_) +
          ",\"headers\":true,\"max_payload\":1048576,\"auth_required\":true,\"nonce\":\"" + nonce + "\"}\r\n";
      (void)!::send(c, info.data(), info.size(), MSG_NOSIGNAL);
      std::string got;
      bool ponged = false;
      char buf[4096];
      for (ssize_t n; (n = ::recv(c, buf, sizeof buf, 0)) > 0;) {
        got.append(buf, static_cast<std::size_t>(n));
        if (!ponged && got.find("PING\r\n") != std::string::npos) {
          ponged = true;
          (void)!::send(c, "PONG\r\n", 6, MSG_NOSIGNAL);
        }
      }
      ::close(c);
      std::lock_guard<std::mutex> lock(mu_);
      received_.push_back(got);
      ended_.notify_all();
    }
  }

  std::vector<std::string> nonces_;
  int fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable ended_;
  std::vector<std::string> received_;
};

fs::path write_seed_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()) + ".nk");
  std::ofstream(p) << text;
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
  return p;
}

// The "sig" value of a CONNECT line; empty when there is none.
std::string sig_of(const std::string& bytes) {
  const std::string key = "\"sig\":\"";
  const std::size_t at = bytes.find(key);
  if (at == std::string::npos) return {};
  return bytes.substr(at + key.size(), bytes.find('"', at + key.size()) - at - key.size());
}

TEST(NkeyLogin, ANonceWhoseSignatureBeginsWithZeroIsSignedAgainOnAFreshConnection) {
  ScriptedServer server({kZeroSignatureNonce, kPlainNonce});
  ASSERT_GT(server.port(), 0);
  const fs::path seed = write_seed_file("carol", std::string(kCarolSeed) + "\n");
  {
    auto c = Client::connect("nats://127.0.0.1:" + std::to_string(server.port()),
                             {.name = "carol", .nkey_public = kCarolNkey, .nkey_seed_file = seed, .reconnect = {.enabled = false}});
    ASSERT_TRUE(c) << c.error().message();
    EXPECT_TRUE(c->connected());
  }
  fs::remove(seed);
  // The client has closed its second connection; the server thread sees that end on its own time.
  const std::vector<std::string> got = server.received(2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].find("CONNECT"), std::string::npos) << "the first connection must send nothing: " << got[0];
  ASSERT_NE(got[1].find("CONNECT {"), std::string::npos) << got[1];
  EXPECT_NE(got[1].find(std::string("\"nkey\":\"") + kCarolNkey + "\""), std::string::npos) << got[1];
  const std::string sig = sig_of(got[1]);
  EXPECT_EQ(sig.size(), 86u) << got[1];  // 64 bytes, base64 without padding
  EXPECT_EQ(sig.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"), std::string::npos) << sig;
}

TEST(NkeyLogin, TheSeedFileIsCheckedBeforeConnecting) {
  const std::string url = "nats://127.0.0.1:1";  // never reached
  auto missing = Client::connect(url, {.nkey_public = kCarolNkey, .nkey_seed_file = "/nonexistent/carol.nk"});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  EXPECT_EQ(missing.error().field(), "nkey_seed_file");
  EXPECT_NE(missing.error().message().find("/nonexistent/carol.nk"), std::string::npos) << missing.error().message();

  std::string typo = kCarolSeed;
  typo[20] = typo[20] == 'A' ? 'B' : 'A';
  const fs::path bad = write_seed_file("typo", typo + "\n");
  auto wrong = Client::connect(url, {.nkey_public = kCarolNkey, .nkey_seed_file = bad});
  fs::remove(bad);
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(wrong.error().field(), "nkey_seed_file");
  EXPECT_EQ(wrong.error().message().find(typo), std::string::npos) << "never quote the file: " << wrong.error().message();
}

}  // namespace
}  // namespace avateer::net
