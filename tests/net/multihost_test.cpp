// Multi-host topologies on one machine: the shipped configs (net/configs) pass nats-server's config
// test, and a leaf-node tree in network namespaces carries two users from two sites to a renderer
// at the hub, forwarding a channel over a leaf link only where someone on the far side subscribes.
//
// Topology of MultiHost.LeafSitesReachTheHubRenderer (the hub's namespace is the issue's "third
// site", where the renderer sits); every namespace and veth is named avt<pid>...:
//
//   site 1: avt<pid>s1             hub: avt<pid>h                      site 2: avt<pid>s2
//   leaf.conf, :4222               hub.conf, :4222 clients,            leaf.conf, :4222
//                                  :7422 leaf nodes, :8222 monitoring
//   10.77.1.2 ====== veth ====== 10.77.1.1    10.77.2.1 ====== veth ====== 10.77.2.2
//   capturers alice (30 Hz) and    renderer of alice + bob             capturer bob (30 Hz),
//   carol (nobody subscribes)                                          viewer of alice
//
// The servers run the shipped files unchanged (leaf.conf takes its hub URL and name from the
// environment). Needs root for `ip netns`; skips with a message otherwise.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "multihost_support.h"
#include "net_test_support.h"

namespace avateer::net {
namespace {

using namespace testing;
namespace fs = std::filesystem;

// The ports in net/configs/hub.conf and leaf.conf (each namespace has its own port space).
constexpr int kClientPort = 4222;
constexpr int kLeafPort = 7422;
constexpr int kMonitorPort = 8222;
constexpr int kRoutePort = 6222;  // cluster-node.conf.example
const char* const kRoom = "lab";
// Capture rate and length of alice and bob; carol publishes kCarolFrames at once.
constexpr int kHz = 30;
constexpr int kSeconds = 3;
constexpr int kCarolFrames = 200;
// The share of published frames a subscriber must receive.
constexpr double kMinShare = 0.8;

fs::path config(const char* name) { return fs::path(AVATEER_NET_CONFIGS) / name; }

std::vector<std::string> leaf_env(const std::string& site, const std::string& hub_address) {
  return {"AVATEER_SITE_NAME=" + site, "AVATEER_HUB_URL=nats-leaf://" + hub_address + ":" + std::to_string(kLeafPort)};
}

// A scratch folder for the children's output, removed at the end.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("avt" + std::to_string(::getpid()) + "-multihost");
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// Children started by a test, each with its output files; stopped in reverse order at the end,
// and their logs printed when the test failed.
class Processes {
 public:
  explicit Processes(fs::path dir) : dir_(std::move(dir)) {}
  ~Processes() {
    if (::testing::Test::HasFailure()) {
      for (const std::string& name : names_) {
        std::cout << "--- " << name << " stdout:\n" << file_tail(out(name)) << "--- " << name << " stderr:\n" << file_tail(err(name)) << "\n";
      }
    }
    while (!children_.empty()) children_.pop_back();  // ~ChildProcess stops it
  }
  // Starts `argv` (stdout to <name>.out, stderr to <name>.err); nullptr when it could not start.
  ChildProcess* start(const std::string& name, std::vector<std::string> argv, std::vector<std::string> env = {}, bool stdin_pipe = false) {
    auto child = ChildProcess::start(
        {.argv = std::move(argv), .env_changes = std::move(env), .stdout_path = out(name), .stderr_path = err(name), .stdin_pipe = stdin_pipe});
    EXPECT_TRUE(child) << name << ": " << child.error().message();
    if (!child) return nullptr;
    names_.push_back(name);
    children_.push_back(std::move(child).value());
    return &children_.back();
  }
  fs::path out(const std::string& name) const { return dir_ / (name + ".out"); }
  fs::path err(const std::string& name) const { return dir_ / (name + ".err"); }
  std::string output(const std::string& name) const { return file_tail(out(name), 1 << 20); }

 private:
  fs::path dir_;
  std::vector<std::string> names_;
  std::deque<ChildProcess> children_;  // stable addresses
};

// "received <user> <n>" lines of a renderer's output.
std::map<std::string, std::uint64_t> received_counts(const std::string& output) {
  std::map<std::string, std::uint64_t> counts;
  std::istringstream in(output);
  for (std::string word, user; in >> word;) {
    std::uint64_t n = 0;
    if (word == "received" && in >> user >> n) counts[user] = n;
  }
  return counts;
}

// "published <n>" of a capturer, or -1.
long published_count(const std::string& output) {
  std::istringstream in(output);
  std::string word;
  long n = -1;
  return in >> word >> n && word == "published" ? n : -1;
}

Result<std::string> hub_leafz(const NetnsStar& star) { return http_get_in_netns(star.hub(), kMonitorPort, "/leafz?subs=1"); }
std::string leafz_text(const NetnsStar& star) {
  auto leafz = hub_leafz(star);
  return leafz ? *leafz : leafz.error().message();
}

// --- The shipped configs pass `nats-server -t` (no root needed).

TEST(ShippedConfigs, PassTheConfigTest) {
  const std::vector<std::pair<fs::path, std::vector<std::string>>> cases = {
      {config("hub.conf"), {}},
      {config("leaf.conf"), leaf_env("site-1", "10.77.1.1")},
      {config("cluster-node.conf.example"), {"AVATEER_NODE_NAME=nats-1"}},
  };
  for (const auto& [file, env] : cases) {
    CommandResult r = run_command({AVATEER_NATS_SERVER, "-c", file.string(), "-t"}, env);
    EXPECT_EQ(r.exit_code, 0) << file << ": " << r.output;
    EXPECT_NE(r.output.find("is valid"), std::string::npos) << file << ": " << r.output;
  }
}

TEST(ShippedConfigs, LeafRefusesToStartWithoutItsEnvironment) {
  CommandResult r = run_command({AVATEER_NATS_SERVER, "-c", config("leaf.conf").string(), "-t"}, {"AVATEER_SITE_NAME", "AVATEER_HUB_URL"});
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("AVATEER_SITE_NAME"), std::string::npos) << r.output;
}

// Creates the star or explains why the test cannot run; `skip` is set when it should skip.
std::optional<NetnsStar> make_star(int sites, const std::string& suffix, std::string* skip) {
  const std::string ip = find_executable("ip");
  if (ip.empty()) {
    *skip = "needs the `ip` tool (iproute2) and CAP_NET_ADMIN for network namespaces; `ip` is not installed";
    return std::nullopt;
  }
  auto star = NetnsStar::create(ip, "avt" + std::to_string(::getpid()) + suffix, sites);
  if (!star && star.error().kind() == ErrorKind::kUnsupported) {
    *skip = "needs CAP_NET_ADMIN (run as root) for network namespaces (ip netns, veth pairs): " + star.error().message();
    return std::nullopt;
  }
  EXPECT_TRUE(star) << star.error().message();
  if (!star) return std::nullopt;
  return std::move(star).value();
}

// --- A hub and two leaf sites; renderer at the hub.

TEST(MultiHost, LeafSitesReachTheHubRenderer) {
  std::string skip;
  std::optional<NetnsStar> star = make_star(2, "", &skip);  // declared first: deleted last
  if (!skip.empty()) GTEST_SKIP() << skip;
  ASSERT_TRUE(star);
  ScratchDir scratch;
  Processes procs(scratch.path);
  const auto in = [&](const std::string& ns, std::vector<std::string> cmd) {
    std::vector<std::string> argv = star->exec_in(ns);
    argv.insert(argv.end(), cmd.begin(), cmd.end());
    return argv;
  };
  const std::string local = "nats://127.0.0.1:" + std::to_string(kClientPort);

  // Servers: the hub, then one leaf per site pointing at the hub's address on its link.
  ASSERT_TRUE(procs.start("hub", in(star->hub(), {AVATEER_NATS_SERVER, "-c", config("hub.conf").string()})));
  ASSERT_TRUE(wait_until([&] { return nats_greets_in_netns(star->hub(), kClientPort); })) << "the hub did not start";
  for (int k = 1; k <= 2; ++k) {
    const std::string name = "leaf" + std::to_string(k);
    ASSERT_TRUE(procs.start(name, in(star->site(k), {AVATEER_NATS_SERVER, "-c", config("leaf.conf").string()}),
                            leaf_env("site-" + std::to_string(k), NetnsStar::hub_address(k))));
  }
  ASSERT_TRUE(wait_until(
      [&] {
        auto leafz = hub_leafz(*star);
        return leafz && json_number(*leafz, "leafnodes").value_or(0) == 2;
      },
      10s))
      << "the leaf nodes did not connect to the hub";
  for (int k = 1; k <= 2; ++k) ASSERT_TRUE(wait_until([&] { return nats_greets_in_netns(star->site(k), kClientPort); }));

  // Renderer at the hub (alice and bob); a viewer of alice at site 2.
  ChildProcess* renderer = procs.start("renderer", in(star->hub(), {AVATEER_SITE_RENDERER, local, kRoom, "alice,bob"}), {}, true);
  ChildProcess* viewer = procs.start("viewer", in(star->site(2), {AVATEER_SITE_RENDERER, local, kRoom, "alice"}), {}, true);
  ASSERT_TRUE(renderer && viewer);
  ASSERT_TRUE(wait_until([&] { return procs.output("renderer") == "ready\n" && procs.output("viewer") == "ready\n"; }));
  // The viewer's interest has reached the hub (and so the hub's interest reaches site 1).
  ASSERT_TRUE(wait_until([&] {
    auto leafz = hub_leafz(*star);
    auto site2 = leafz ? find_leaf(*leafz, NetnsStar::site_address(2)) : std::nullopt;
    return site2 && site2->subscriptions.find("avateer.lab.alice.body") != std::string::npos;
  })) << "site 2's subscription did not reach the hub: "
      << leafz_text(*star);
  auto before = hub_leafz(*star);
  ASSERT_TRUE(before) << before.error().message();
  const LeafLink site1_before = find_leaf(*before, NetnsStar::site_address(1)).value_or(LeafLink{});
  const LeafLink site2_before = find_leaf(*before, NetnsStar::site_address(2)).value_or(LeafLink{});

  // Capturers: alice and carol at site 1, bob at site 2. Nobody subscribes to carol.
  const std::string hz = std::to_string(kHz), seconds = std::to_string(kSeconds);
  ChildProcess* alice = procs.start("alice", in(star->site(1), {AVATEER_SITE_CAPTURER, local, kRoom, "alice", hz, seconds}));
  ChildProcess* bob = procs.start("bob", in(star->site(2), {AVATEER_SITE_CAPTURER, local, kRoom, "bob", hz, seconds}));
  ChildProcess* carol = procs.start("carol", in(star->site(1), {AVATEER_TEST_PUBLISHER, local, kRoom, "carol", std::to_string(kCarolFrames)}));
  ASSERT_TRUE(alice && bob && carol);
  for (ChildProcess* c : {alice, bob, carol}) ASSERT_EQ(c->wait(std::chrono::seconds(kSeconds + 10)), std::optional<int>(0));
  const long alice_sent = published_count(procs.output("alice")), bob_sent = published_count(procs.output("bob"));
  ASSERT_EQ(alice_sent, kHz * kSeconds);
  ASSERT_EQ(bob_sent, kHz * kSeconds);

  // Let the last frames cross the links (normally at once), then stop the renderers.
  LeafLink site1, site2;
  (void)wait_until(
      [&] {
        auto leafz = hub_leafz(*star);
        if (!leafz) return false;
        site1 = find_leaf(*leafz, NetnsStar::site_address(1)).value_or(LeafLink{});
        site2 = find_leaf(*leafz, NetnsStar::site_address(2)).value_or(LeafLink{});
        return site1.in_msgs - site1_before.in_msgs >= static_cast<std::uint64_t>(alice_sent) &&
               site2.in_msgs - site2_before.in_msgs >= static_cast<std::uint64_t>(bob_sent) &&
               site2.out_msgs - site2_before.out_msgs >= static_cast<std::uint64_t>(alice_sent);
      },
      3s);
  std::this_thread::sleep_for(200ms);
  for (ChildProcess* c : {renderer, viewer}) {
    c->close_stdin();
    ASSERT_EQ(c->wait(5s), std::optional<int>(0));
  }
  auto after = hub_leafz(*star);
  ASSERT_TRUE(after) << after.error().message();
  site1 = find_leaf(*after, NetnsStar::site_address(1)).value_or(LeafLink{});
  site2 = find_leaf(*after, NetnsStar::site_address(2)).value_or(LeafLink{});
  const std::uint64_t site1_up = site1.in_msgs - site1_before.in_msgs, site1_down = site1.out_msgs - site1_before.out_msgs;
  const std::uint64_t site2_up = site2.in_msgs - site2_before.in_msgs, site2_down = site2.out_msgs - site2_before.out_msgs;
  std::map<std::string, std::uint64_t> at_hub = received_counts(procs.output("renderer"));
  std::map<std::string, std::uint64_t> at_site2 = received_counts(procs.output("viewer"));

  std::cout << "published: alice " << alice_sent << " (site 1, " << kHz << " Hz), bob " << bob_sent << " (site 2), carol " << kCarolFrames
            << " (site 1, unsubscribed)\n"
            << "hub renderer received: alice " << at_hub["alice"] << ", bob " << at_hub["bob"] << "\n"
            << "site-2 viewer received: alice " << at_site2["alice"] << "\n"
            << "hub /leafz: site 1 -> hub " << site1_up << " msgs, hub -> site 1 " << site1_down << "; site 2 -> hub " << site2_up
            << ", hub -> site 2 " << site2_down << "\n";

  // Both users reach the renderer at the hub through the leaf links.
  EXPECT_GE(at_hub["alice"], static_cast<std::uint64_t>(kMinShare * alice_sent));
  EXPECT_GE(at_hub["bob"], static_cast<std::uint64_t>(kMinShare * bob_sent));
  EXPECT_LE(at_hub["alice"], static_cast<std::uint64_t>(alice_sent));
  EXPECT_LE(at_hub["bob"], static_cast<std::uint64_t>(bob_sent));
  // Alice crosses hub -> site 2 because site 2 subscribes to her.
  EXPECT_GE(at_site2["alice"], static_cast<std::uint64_t>(kMinShare * alice_sent));
  // Interest-based forwarding: carol (nobody subscribes) never leaves site 1, so site 1 sends the
  // hub alice's frames only; bob (subscribed at the hub only) never goes down to site 1; and
  // site 2 receives alice only.
  EXPECT_GE(site1_up, at_hub["alice"]);
  EXPECT_LE(site1_up, static_cast<std::uint64_t>(alice_sent)) << "carol's frames crossed the link";
  EXPECT_EQ(site1_down, 0u) << "frames went down to site 1, where nobody subscribes";
  EXPECT_GE(site2_up, at_hub["bob"]);
  EXPECT_LE(site2_up, static_cast<std::uint64_t>(bob_sent));
  EXPECT_GE(site2_down, at_site2["alice"]);
  EXPECT_LE(site2_down, static_cast<std::uint64_t>(alice_sent));
}

// --- The cluster example, with its three host names replaced by namespace addresses.

TEST(MultiHost, ClusterExampleFormsAFullMesh) {
  std::string skip;
  std::optional<NetnsStar> star = make_star(2, "c", &skip);
  if (!skip.empty()) GTEST_SKIP() << skip;
  ASSERT_TRUE(star);
  ASSERT_TRUE(star->enable_forwarding());
  ScratchDir scratch;
  Processes procs(scratch.path);
  // Node 1 in the hub namespace (reached from the sites at 10.77.<k>.1), nodes 2 and 3 at the sites.
  const std::vector<std::string> node_ns = {star->hub(), star->site(1), star->site(2)};
  const std::vector<std::string> node_address = {NetnsStar::hub_address(1), NetnsStar::site_address(1), NetnsStar::site_address(2)};
  std::string text = file_tail(config("cluster-node.conf.example"), 1 << 20);
  for (int i = 0; i < 3; ++i) {
    const std::string host = "nats-" + std::to_string(i + 1) + ".example.net";
    for (std::size_t at; (at = text.find(host)) != std::string::npos;) text.replace(at, host.size(), node_address[i]);
  }
  ASSERT_EQ(text.find("example.net:" + std::to_string(kRoutePort)), std::string::npos);
  const fs::path conf = scratch.path / "cluster-node.conf";
  std::ofstream(conf) << text;
  for (int i = 0; i < 3; ++i) {
    std::vector<std::string> argv = star->exec_in(node_ns[i]);
    argv.insert(argv.end(), {AVATEER_NATS_SERVER, "-c", conf.string()});
    ASSERT_TRUE(procs.start("node" + std::to_string(i + 1), argv, {"AVATEER_NODE_NAME=nats-" + std::to_string(i + 1)}));
  }
  // Each node routes to the two others.
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(wait_until(
        [&] {
          auto routez = http_get_in_netns(node_ns[i], kMonitorPort, "/routez");
          return routez && json_number(*routez, "num_routes").value_or(0) == 2;
        },
        10s))
        << "node " << i + 1 << " has not routed to both others";
  }
  // A frame published at node 3 reaches a renderer at node 2 through the routes.
  const std::string local = "nats://127.0.0.1:" + std::to_string(kClientPort);
  std::vector<std::string> render = star->exec_in(node_ns[1]), capture = star->exec_in(node_ns[2]);
  render.insert(render.end(), {AVATEER_SITE_RENDERER, local, kRoom, "dora"});
  capture.insert(capture.end(), {AVATEER_TEST_PUBLISHER, local, kRoom, "dora", "50"});
  ChildProcess* renderer = procs.start("renderer", render, {}, true);
  ASSERT_TRUE(renderer);
  ASSERT_TRUE(wait_until([&] { return procs.output("renderer") == "ready\n"; }));
  // Node 2's interest has reached node 3 over their route.
  ASSERT_TRUE(wait_until([&] {
    auto routez = http_get_in_netns(node_ns[2], kMonitorPort, "/routez?subs=1");
    return routez && routez->find("avateer.lab.dora.body") != std::string::npos;
  })) << "node 2's subscription did not reach node 3";
  ChildProcess* publisher = procs.start("publisher", capture);
  ASSERT_TRUE(publisher);
  ASSERT_EQ(publisher->wait(10s), std::optional<int>(0));
  // Node 2 has received the frames over its routes; then give the renderer a moment.
  (void)wait_until([&] {
    auto routez = http_get_in_netns(node_ns[1], kMonitorPort, "/routez");
    return routez && json_sum(*routez, "in_msgs") >= 50;
  });
  std::this_thread::sleep_for(200ms);
  renderer->close_stdin();
  ASSERT_EQ(renderer->wait(5s), std::optional<int>(0));
  const std::uint64_t got = received_counts(procs.output("renderer"))["dora"];
  std::cout << "cluster: node 3 published 50, node 2 received " << got << "\n";
  EXPECT_EQ(got, 50u);
}

}  // namespace
}  // namespace avateer::net
