// test_net_site_capturer <url> <room> <user> <hz> <seconds>: a capturer at one site of the
// multi-host test. Connects to <url> (retrying for up to 5 s while the site's server starts),
// publishes test_skeleton(user, 0..hz*seconds-1) on avateer.<room>.<user>.body at <hz> frames per
// second, flushes, prints "published <n>" and exits 0; on any failure prints the error to stderr
// and exits 1. Run by multihost_test.cpp inside a network namespace (ip netns exec).
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include "avateer/net/client.h"
#include "test_frames.h"

int main(int argc, char** argv) {
  using namespace avateer::net;
  using Clock = std::chrono::steady_clock;
  if (argc != 6) {
    std::cerr << "usage: test_net_site_capturer <url> <room> <user> <hz> <seconds>\n";
    return 2;
  }
  const std::string url = argv[1], room = argv[2], user = argv[3];
  const double hz = std::strtod(argv[4], nullptr), seconds = std::strtod(argv[5], nullptr);
  if (!(hz > 0 && hz <= 1000 && seconds > 0 && seconds <= 600)) {
    std::cerr << "test_net_site_capturer: need 0 < hz <= 1000 and 0 < seconds <= 600, got " << argv[4] << " and " << argv[5] << "\n";
    return 2;
  }
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  auto client = Client::connect(url, {.name = "avateer-site-capturer-" + user});
  while (!client && Clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    client = Client::connect(url, {.name = "avateer-site-capturer-" + user});
  }
  if (!client) {
    std::cerr << client.error().message() << "\n";
    return 1;
  }
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
  const long frames = static_cast<long>(hz * seconds);
  const auto start = Clock::now();
  for (long i = 0; i < frames; ++i) {
    std::this_thread::sleep_until(start + i * period);
    if (auto s = client->publish_body(room, avateer::net::testing::test_skeleton(user, static_cast<std::uint64_t>(i))); !s) {
      std::cerr << s.error().message() << "\n";
      return 1;
    }
  }
  if (auto s = client->flush(std::chrono::milliseconds(5000)); !s) {
    std::cerr << s.error().message() << "\n";
    return 1;
  }
  std::cout << "published " << frames << std::endl;
  return 0;
}
