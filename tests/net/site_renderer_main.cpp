// test_net_site_renderer <url> <room> <user>[,<user>...]: a renderer at one site of the
// multi-host test. Subscribes to the body channels of the listed users in <room>, waits until the
// server has the subscription, prints "ready", and counts frames until its stdin closes; then
// prints one line "received <user> <frames>" per listed user and one line
// "stats <received> <delivered> <malformed> <dropped> <lost>", and exits 0. On any failure it
// prints the error to stderr and exits 1. Run by multihost_test.cpp inside a network namespace.
#include <cstdint>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "avateer/net/client.h"

int main(int argc, char** argv) {
  using namespace avateer::net;
  if (argc != 4) {
    std::cerr << "usage: test_net_site_renderer <url> <room> <user>[,<user>...]\n";
    return 2;
  }
  ChannelFilter filter{.room = argv[2]};
  std::stringstream users(argv[3]);
  for (std::string u; std::getline(users, u, ',');) filter.users.push_back(u);

  auto client = Client::connect(argv[1], {.name = "avateer-site-renderer"});
  if (!client) {
    std::cerr << client.error().message() << "\n";
    return 1;
  }
  std::mutex mu;
  std::map<std::string, std::uint64_t> frames;  // per user; guarded by mu
  auto sub = client->subscribe_body(filter, [&](const Channel& ch, avateer::schema::SkeletonFrame) {
    std::lock_guard lock(mu);
    ++frames[ch.user];
  });
  if (!sub) {
    std::cerr << sub.error().message() << "\n";
    return 1;
  }
  if (auto s = client->flush(std::chrono::milliseconds(2000)); !s) {
    std::cerr << s.error().message() << "\n";
    return 1;
  }
  std::cout << "ready" << std::endl;

  for (std::string line; std::getline(std::cin, line);) {
  }
  const SubscriptionStats stats = sub->stats();
  sub->reset();
  std::lock_guard lock(mu);
  for (const std::string& u : filter.users) std::cout << "received " << u << " " << frames[u] << "\n";
  std::cout << "stats " << stats.received << " " << stats.delivered << " " << stats.malformed << " " << stats.dropped << " " << stats.lost
            << std::endl;
  return 0;
}
