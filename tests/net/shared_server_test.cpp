// The shared local nats-server (net/shared_server.h) against Debian's nats-server: join, share,
// last one out stops it, dead members pruned, a dead server replaced, the state file's parser.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "avateer/data_schema/files.h"
#include "avateer/net/client.h"
#include "avateer/net/shared_server.h"
#include "testing.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

bool alive(int pid) { return pid > 0 && ::kill(pid, 0) == 0; }

// A pid that certainly names no process any more: a child that exited and was reaped.
int dead_pid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  int status = 0;
  ::waitpid(p, &status, 0);
  return static_cast<int>(p);
}

class SharedServerTest : public ::testing::Test {
 protected:
  net::SharedServerOptions options() const {
    net::SharedServerOptions o;
    o.runtime_dir = dir.path() / "run";
    return o;
  }
  avateer::testing::ScratchDir dir;
};

TEST_F(SharedServerTest, TheFirstStartsItOthersJoinTheLastStopsIt) {
  auto a = net::SharedServer::join(options());
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_TRUE(a->started_it());
  auto b = net::SharedServer::join(options());
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_FALSE(b->started_it());
  EXPECT_EQ(a->url(), b->url());
  EXPECT_EQ(a->server_pid(), b->server_pid());
  const int pid = a->server_pid();
  {
    auto c = net::Client::connect(b->url());
    ASSERT_TRUE(c) << c.error().message();
  }
  auto state = net::parse_shared_state(schema::read_file(a->state_path(), 1 << 16).value(), "state");
  ASSERT_TRUE(state) << state.error().message();
  EXPECT_EQ(state->members.size(), 2u);

  ASSERT_TRUE(a->leave());  // the starter leaves first: the server stays for b
  EXPECT_TRUE(alive(pid));
  auto c = net::Client::connect(b->url());
  ASSERT_TRUE(c) << c.error().message();
  c = net::Client::connect(b->url());
  ASSERT_TRUE(b->leave());  // the last one out
  EXPECT_FALSE(fs::exists(b->state_path()));
  for (int i = 0; i < 100 && alive(pid); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  int status = 0;
  (void)::waitpid(pid, &status, WNOHANG);
  EXPECT_FALSE(alive(pid)) << "the server outlived its last member";
}

TEST_F(SharedServerTest, MembersThatDiedAreNotWaitedFor) {
  auto a = net::SharedServer::join(options());
  ASSERT_TRUE(a) << a.error().message();
  const int pid = a->server_pid();
  // A member killed with -9 never left: add a dead pid to the list by hand.
  auto state = net::parse_shared_state(schema::read_file(a->state_path(), 1 << 16).value(), "state").value();
  state.members.push_back(dead_pid());
  ASSERT_TRUE(schema::write_file_atomic(a->state_path(), net::format_shared_state(state)));
  ASSERT_TRUE(a->leave());
  for (int i = 0; i < 100 && alive(pid); ++i) {
    int status = 0;
    (void)::waitpid(pid, &status, WNOHANG);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_FALSE(alive(pid));
}

TEST_F(SharedServerTest, ADeadServerIsReplaced) {
  auto a = net::SharedServer::join(options());
  ASSERT_TRUE(a) << a.error().message();
  const int old_pid = a->server_pid();
  ::kill(old_pid, SIGKILL);
  int status = 0;
  ::waitpid(old_pid, &status, 0);  // ours: this process started it
  auto b = net::SharedServer::join(options());
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_TRUE(b->started_it());
  EXPECT_NE(b->server_pid(), old_pid);
  auto c = net::Client::connect(b->url());
  EXPECT_TRUE(c) << c.error().message();
  EXPECT_TRUE(a->leave());  // a's server is gone: leaving does not stop b's
  EXPECT_TRUE(alive(b->server_pid()));
}

TEST_F(SharedServerTest, ADamagedStateFileIsReplacedNotTrusted) {
  fs::create_directories(options().runtime_dir);
  std::ofstream(options().runtime_dir / "nats-shared.state") << "avateer-shared-nats 1\nurl nats://127.0.0.1:1\npid 1\n";
  auto a = net::SharedServer::join(options());  // pid 1 is init, port 1 greets nobody
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_TRUE(a->started_it());
  EXPECT_NE(a->server_pid(), 1);
}

TEST(SharedState, ParsesAndRefuses) {
  const std::string good = "avateer-shared-nats 1\nurl nats://127.0.0.1:4222\npid 42\nwork_dir /tmp/x\nmember 7\nmember 8\n";
  auto s = net::parse_shared_state(good, "state");
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->url, "nats://127.0.0.1:4222");
  EXPECT_EQ(s->pid, 42);
  EXPECT_EQ(s->members, (std::vector<int>{7, 8}));
  EXPECT_EQ(net::format_shared_state(*s), good);
  for (const std::string bad : {"", "avateer-shared-nats 2\n", "other 1\nurl nats://h:1\npid 2\n", "avateer-shared-nats 1\nurl nats://h:1\n",
                                "avateer-shared-nats 1\nurl http://h:1\npid 2\n", "avateer-shared-nats 1\nurl nats://h:1\npid -3\n",
                                "avateer-shared-nats 1\nurl nats://h:1\npid 2\nmember x\n", "avateer-shared-nats 1\nurl nats://h\npid 2\n",
                                "avateer-shared-nats 1\nnonsense\n", "avateer-shared-nats 1\nurl nats://h:1\npid 2\ncolour blue\n"}) {
    auto r = net::parse_shared_state(bad, "state");
    EXPECT_FALSE(r) << bad;
    if (!r) {
      EXPECT_NE(r.error().message().find("state"), std::string::npos);
    }
  }
}

}  // namespace
