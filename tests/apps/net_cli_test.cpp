// avateer-net as a user runs it (net label): `serve` starts the shared local nats-server, `who`,
// `record`, `replay` into another room and `stats` join it without a URL, and the server goes
// when `serve` (its last member) gets SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "avateer/data_schema/recording.h"
#include "run_program.h"
#include "testing.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

bool wait_until(const std::function<bool()>& ready, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return ready();
}

TEST(NetCli, ServeWhoRecordReplayStatsOnTheSharedServer) {
  avateer::testing::ScratchDir dir;
  const fs::path run = dir / "xdg";
  fs::create_directories(run);
  ::setenv("XDG_RUNTIME_DIR", run.c_str(), 1);  // this test's own shared server
  const fs::path state = run / "avateer" / "nats-shared.state";

  fs::create_directories(dir / "serve");
  const auto serve = avateer::testing::spawn_program(AVATEER_NET_BIN, {"serve"}, dir / "serve");
  ASSERT_GT(serve.pid, 0);
  ASSERT_TRUE(wait_until([&] { return fs::exists(state); }, 20)) << slurp(serve.err);
  ASSERT_TRUE(wait_until([&] { return slurp(serve.out).find("nats://") != std::string::npos; }, 5));
  const std::string url = slurp(serve.out).substr(0, slurp(serve.out).find(' '));

  fs::create_directories(dir / "who");
  auto who = avateer::testing::run_program(AVATEER_NET_BIN, {"who", "--room", "lab"}, dir / "who");
  EXPECT_EQ(avateer::testing::describe(who), "exited with 0") << who.err;
  EXPECT_NE(who.out.find("0 in room lab"), std::string::npos) << who.out;

  // Record the room while two users publish, then replay it into another room under `stats`.
  const fs::path rec = dir / "lab.avrec";
  fs::create_directories(dir / "record");
  const auto recorder =
      avateer::testing::spawn_program(AVATEER_NET_BIN, {"record", "--room", "lab", "--out", rec.string(), "--seconds", "4"}, dir / "record");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // subscribed by then
  fs::create_directories(dir / "pub");
  for (const std::string user : {"alice", "bob"}) {
    auto p = avateer::testing::run_program(AVATEER_TEST_PUBLISHER, {url, "lab", user, "40"}, dir / "pub");
    ASSERT_EQ(avateer::testing::describe(p), "exited with 0") << p.err;
  }
  const auto recorded = avateer::testing::wait_program(recorder);
  ASSERT_EQ(avateer::testing::describe(recorded), "exited with 0") << recorded.err;
  EXPECT_NE(recorded.out.find("recorded 80 messages"), std::string::npos) << recorded.out;
  auto r = schema::read_recording(rec);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->messages.size(), 80u);

  fs::create_directories(dir / "stats");
  const auto stats = avateer::testing::spawn_program(AVATEER_NET_BIN, {"stats", "--room", "demo", "--seconds", "4"}, dir / "stats");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  fs::create_directories(dir / "replay");
  auto replayed = avateer::testing::run_program(AVATEER_NET_BIN, {"replay", rec.string(), "--room", "demo"}, dir / "replay");
  EXPECT_EQ(avateer::testing::describe(replayed), "exited with 0") << replayed.err;
  EXPECT_NE(replayed.out.find("replayed 80 messages"), std::string::npos) << replayed.out;
  const auto s = avateer::testing::wait_program(stats);
  ASSERT_EQ(avateer::testing::describe(s), "exited with 0") << s.err;
  // The last table: alice and bob, 40 body frames each, none lost.
  for (const std::string user : {"alice", "bob"}) {
    const std::regex row(user + R"(\s+body\s+40\s+\S+\s+0\s+)");
    EXPECT_TRUE(std::regex_search(s.out, row)) << s.out;
  }

  // serve leaves on SIGTERM: the last member stops the server.
  ::kill(serve.pid, SIGTERM);
  const auto ended = avateer::testing::wait_program(serve);
  EXPECT_EQ(avateer::testing::describe(ended), "exited with 0") << ended.err;
  EXPECT_TRUE(wait_until([&] { return !fs::exists(state); }, 5));
  ::unsetenv("XDG_RUNTIME_DIR");
}

}  // namespace
