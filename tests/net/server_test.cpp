// LocalServer against Debian's real nats-server: start, greet, stop, kill, restart.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include <unistd.h>

#include "avateer/net/client.h"
#include "net_test_support.h"

namespace avateer::net {
namespace {

using namespace testing;

TEST(LocalServer, StartsOnAFreeLoopbackPortAndAcceptsClients) {
  auto a = LocalServer::start(server_options());
  ASSERT_TRUE(a) << a.error().message();
  auto b = LocalServer::start(server_options());
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_GT(a->port(), 0);
  EXPECT_EQ(a->url(), "nats://127.0.0.1:" + std::to_string(a->port()));
  EXPECT_NE(a->port(), b->port());
  EXPECT_GT(a->pid(), 0);
  EXPECT_TRUE(a->running());
  auto c = Client::connect(a->url());
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_TRUE(c->connected());
  EXPECT_EQ(c->connected_url(), a->url());
  auto log = a->read_log();
  ASSERT_TRUE(log) << log.error().message();
  EXPECT_NE(log->find("Server is ready"), std::string::npos) << *log;
  EXPECT_NE(log->find("127.0.0.1:" + std::to_string(a->port())), std::string::npos) << *log;
}

TEST(LocalServer, DestructionStopsTheProcessAndRemovesItsFolder) {
  int pid = -1;
  std::filesystem::path dir;
  {
    auto s = LocalServer::start(server_options());
    ASSERT_TRUE(s) << s.error().message();
    pid = s->pid();
    dir = s->work_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "nats-server.log"));
    ASSERT_FALSE(process_gone(pid));
  }
  EXPECT_TRUE(process_gone(pid)) << "nats-server " << pid << " outlived its LocalServer";
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(LocalServer, StopIsGracefulAndIdempotent) {
  auto s = LocalServer::start(server_options());
  ASSERT_TRUE(s) << s.error().message();
  const int pid = s->pid();
  ASSERT_TRUE(s->stop());
  EXPECT_TRUE(process_gone(pid));
  EXPECT_EQ(s->pid(), -1);
  EXPECT_FALSE(s->running());
  EXPECT_TRUE(s->stop());
  // SIGTERM let it shut down cleanly: it logged its exit.
  EXPECT_NE(s->read_log()->find("Server Exiting"), std::string::npos) << *s->read_log();
}

TEST(LocalServer, KillThenRestartOnTheSamePort) {
  auto s = LocalServer::start(server_options());
  ASSERT_TRUE(s) << s.error().message();
  const int port = s->port();
  const int first = s->pid();
  s->kill();
  EXPECT_TRUE(process_gone(first));
  EXPECT_FALSE(s->running());
  EXPECT_FALSE(Client::connect(s->url(), {.connect_timeout = 500ms}));
  ASSERT_TRUE(s->restart()) << s->read_log().value();
  EXPECT_EQ(s->port(), port);
  EXPECT_NE(s->pid(), first);
  EXPECT_TRUE(s->running());
  EXPECT_TRUE(Client::connect(s->url()));
  EXPECT_FALSE(s->restart());  // still running
}

TEST(LocalServer, AChosenPortInUseFailsWithTheServersReason) {
  auto a = LocalServer::start(server_options());
  ASSERT_TRUE(a) << a.error().message();
  LocalServerOptions o = server_options();
  o.port = a->port();
  o.start_timeout = 3000ms;
  const auto t0 = std::chrono::steady_clock::now();
  auto b = LocalServer::start(o);
  ASSERT_FALSE(b);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3000ms);  // it noticed the exit, not the timeout
  EXPECT_EQ(b.error().kind(), ErrorKind::kIo);
  EXPECT_NE(b.error().what().find("address already in use"), std::string::npos) << b.error().message();
}

TEST(LocalServer, KeepsAGivenWorkFolderAndHonoursMaxPayload) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("avateer-net-test-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}()));
  {
    LocalServerOptions o = server_options();
    o.work_dir = dir;
    o.max_payload_bytes = 2 << 20;
    auto s = LocalServer::start(o);
    ASSERT_TRUE(s) << s.error().message();
    EXPECT_EQ(s->log_path(), dir / "nats-server.log");
    auto c = Client::connect(s->url());
    ASSERT_TRUE(c);
    const std::vector<std::uint8_t> big((2 << 20) - 64, 1), too_big((2 << 20) + 1, 1);
    EXPECT_TRUE(c->publish("x.y", big));
    auto r = c->publish("x.y", too_big);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().kind(), ErrorKind::kTooLarge) << r.error().message();
    EXPECT_EQ(r.error().source(), "x.y");
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "nats-server.log"));
  std::filesystem::remove_all(dir);
}

TEST(LocalServer, PickFreePortGivesAUserPort) {
  auto p = pick_free_port();
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_GT(p.value(), 1023);
  EXPECT_LE(p.value(), 65535);
}

}  // namespace
}  // namespace avateer::net
