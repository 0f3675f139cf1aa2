// Helpers for multihost_test.cpp: network namespaces in a star, child processes inside them, and
// plain TCP/HTTP probes made from inside a namespace.
//
//   Result<NetnsStar> star = NetnsStar::create(ip, "avt" + std::to_string(::getpid()), 2);
//   if (!star && star.error().kind() == ErrorKind::kUnsupported) GTEST_SKIP() << star.error().message();
//   Result<ChildProcess> hub = ChildProcess::start({.argv = {ip, "netns", "exec", star->hub(), ...}, ...});
//   Result<std::string> leafz = http_get_in_netns(star->hub(), 8222, "/leafz");
//   // ~ChildProcess: SIGTERM, then SIGKILL; ~NetnsStar: veths and namespaces deleted.
//
// Needs root (CAP_NET_ADMIN for `ip netns add`, CAP_SYS_ADMIN for setns and `ip netns exec`).
// Not thread-safe; use from the test's main thread (children get PR_SET_PDEATHSIG, which fires
// when the thread that started them exits). Children are reaped by their own PID only.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::net::testing {

// The first of $PATH, /usr/sbin, /sbin, /usr/bin, /bin that holds an executable `name`; empty
// when none does.
std::string find_executable(std::string_view name);

// `environ` with `changes` applied: "NAME=value" sets NAME, a bare "NAME" removes it.
std::vector<std::string> environment_with(const std::vector<std::string>& changes);

// Runs a command to completion and returns its exit code (-1 when it could not run or was
// killed) with stdout and stderr together.
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
CommandResult run_command(const std::vector<std::string>& argv, const std::vector<std::string>& env_changes = {});

// A child process: fork + execve, stdin from a pipe (close_stdin() sends EOF) or /dev/null,
// stdout and stderr appended to files. Dies with SIGKILL when the starting thread exits.
class ChildProcess {
 public:
  struct Options {
    std::vector<std::string> argv;         // argv[0] is an absolute path
    std::vector<std::string> env_changes;  // see environment_with()
    std::filesystem::path stdout_path;     // required
    std::filesystem::path stderr_path;     // required
    bool stdin_pipe = false;
  };
  // Fails (kIo) when a file cannot be opened or fork fails; an exec failure shows as exit 127
  // with the reason in stderr_path.
  static Result<ChildProcess> start(const Options& options);

  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();  // stop()

  int pid() const { return pid_; }
  void close_stdin();
  // The exit code once the child has exited (128 + signal when killed), or nullopt after
  // `timeout`. Reaps the child.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  // SIGTERM, up to 3 s, then SIGKILL; reaps. Does nothing once reaped.
  void stop();

 private:
  ChildProcess(int pid, int stdin_fd) : pid_(pid), stdin_fd_(stdin_fd) {}
  int pid_ = -1;
  int stdin_fd_ = -1;
};

// Network namespaces in a star: a hub namespace `<prefix>h` and sites `<prefix>s1..N`, site k
// linked to the hub by the veth pair `<prefix>v<k>h` (hub side, 10.77.<k>.1/24) and `<prefix>v<k>s`
// (site side, 10.77.<k>.2/24, default route via 10.77.<k>.1). lo is up everywhere. The hub does
// not forward between sites unless enable_forwarding() is called. The prefix must leave
// interface names below 16 bytes ("avt" + a pid is fine).
class NetnsStar {
 public:
  // Fails with kUnsupported when the first `ip netns add`, `ip netns exec` or `ip link set lo up`
  // is refused (no CAP_NET_ADMIN / CAP_SYS_ADMIN), with kIo when a later step fails (everything made so far is
  // deleted again).
  static Result<NetnsStar> create(const std::string& ip_tool, const std::string& prefix, int sites);

  NetnsStar(NetnsStar&& other) noexcept;
  NetnsStar& operator=(NetnsStar&&) = delete;
  NetnsStar(const NetnsStar&) = delete;
  NetnsStar& operator=(const NetnsStar&) = delete;
  ~NetnsStar();  // deletes the veths, then the namespaces

  const std::string& hub() const { return namespaces_.front(); }
  const std::string& site(int k) const { return namespaces_.at(static_cast<std::size_t>(k)); }  // k = 1..N
  static std::string hub_address(int k) { return "10.77." + std::to_string(k) + ".1"; }
  static std::string site_address(int k) { return "10.77." + std::to_string(k) + ".2"; }
  // `ip netns exec <ns>` as an argv prefix.
  std::vector<std::string> exec_in(const std::string& ns) const { return {ip_, "netns", "exec", ns}; }
  // Routes between the sites through the hub (net.ipv4.ip_forward = 1 in the hub namespace).
  Status enable_forwarding() const;

 private:
  NetnsStar(std::string ip, std::string prefix) : ip_(std::move(ip)), prefix_(std::move(prefix)) {}
  Status ip(const std::vector<std::string>& args) const;
  void destroy();
  std::string ip_;
  std::string prefix_;
  std::vector<std::string> namespaces_;  // [0] the hub, then the sites
  std::vector<std::string> veths_;       // hub-side ends; deleting one deletes its peer
};

// From a thread that has joined network namespace `ns` (setns affects that thread only):
// whether a TCP connection to 127.0.0.1:port receives a NATS "INFO " greeting within 1 s.
bool nats_greets_in_netns(const std::string& ns, int port);
// The body of `GET <path>` from http://127.0.0.1:port inside `ns`. Fails (kIo) on a socket error,
// a timeout (2 s) or a status other than 200.
Result<std::string> http_get_in_netns(const std::string& ns, int port, const std::string& path);

// One leaf connection as the hub's /leafz reports it (the leaf identified by its address).
struct LeafLink {
  std::uint64_t in_msgs = 0;   // messages from the leaf to the hub
  std::uint64_t out_msgs = 0;  // messages from the hub to the leaf
  std::string subscriptions;   // the raw text of its subscriptions_list (with ?subs=1)
};
// The leaf connected from `ip` in a /leafz document, or nullopt when none is.
std::optional<LeafLink> find_leaf(const std::string& leafz_json, const std::string& ip);
// The first unsigned number after `"key":` in `json`, or nullopt.
std::optional<std::uint64_t> json_number(std::string_view json, std::string_view key);
// The sum of every unsigned number after `"key":` in `json` (e.g. in_msgs over all routes).
std::uint64_t json_sum(std::string_view json, std::string_view key);

// The last `bytes` bytes of a text file (empty when it cannot be read).
std::string file_tail(const std::filesystem::path& path, std::size_t bytes = 2000);

}  // namespace avateer::net::testing
