// multihost_support.h: namespaces via `ip`, children via fork + execve, probes via setns threads.
#include "multihost_support.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace avateer::net::testing {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

std::string errno_text(int err) { return std::strerror(err); }

// Reaps `pid` if it has exited; the exit code (128 + signal when killed) or nullopt.
std::optional<int> try_reap(int pid) {
  int status = 0;
  const pid_t r = ::waitpid(pid, &status, WNOHANG);
  if (r != pid) return std::nullopt;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Runs `fn` on a fresh thread that first joins network namespace `ns`.
template <class Fn>
auto in_netns(const std::string& ns, Fn fn) -> Result<decltype(fn())> {
  std::optional<Result<decltype(fn())>> result;
  std::thread worker([&] {
    const std::string path = "/var/run/netns/" + ns;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::setns(fd, CLONE_NEWNET) != 0) {
      const int err = errno;
      if (fd >= 0) ::close(fd);
      result.emplace(Error(ErrorKind::kIo, path, "", "cannot join the network namespace: " + errno_text(err)));
      return;
    }
    ::close(fd);
    result.emplace(fn());
  });
  worker.join();
  return std::move(*result);
}

// A TCP socket connected to 127.0.0.1:port with 1-2 s timeouts, or -1.
int connect_loopback(int port, int timeout_ms) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

std::string find_executable(std::string_view name) {
  std::vector<std::string> dirs;
  if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    for (std::string d; std::getline(ss, d, ':');) dirs.push_back(d);
  }
  for (const char* d : {"/usr/sbin", "/sbin", "/usr/bin", "/bin"}) dirs.emplace_back(d);
  for (const std::string& d : dirs) {
    const std::string candidate = d + "/" + std::string(name);
    if (!d.empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

std::vector<std::string> environment_with(const std::vector<std::string>& changes) {
  const auto name_of = [](std::string_view entry) { return entry.substr(0, entry.find('=')); };
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    bool changed = false;
    for (const std::string& c : changes) changed = changed || name_of(*e) == name_of(c);
    if (!changed) env.emplace_back(*e);
  }
  for (const std::string& c : changes) {
    if (c.find('=') != std::string::npos) env.push_back(c);
  }
  return env;
}

CommandResult run_command(const std::vector<std::string>& argv, const std::vector<std::string>& env_changes) {
  std::vector<std::string> args = argv, env = environment_with(env_changes);
  std::vector<char*> arg_ptrs = pointers(args), env_ptrs = pointers(env);
  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) return {-1, "pipe: " + errno_text(errno)};
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  ::posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  ::posix_spawn_file_actions_adddup2(&actions, out[1], 2);
  pid_t pid = -1;
  const int err = ::posix_spawn(&pid, arg_ptrs[0], &actions, nullptr, arg_ptrs.data(), env_ptrs.data());
  ::posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  CommandResult result;
  if (err != 0) {
    ::close(out[0]);
    return {-1, argv[0] + ": cannot run: " + errno_text(err)};
  }
  char buffer[4096];
  for (ssize_t n; (n = ::read(out[0], buffer, sizeof buffer)) != 0;) {
    if (n > 0)
      result.output.append(buffer, static_cast<std::size_t>(n));
    else if (errno != EINTR)
      break;
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// --- ChildProcess

Result<ChildProcess> ChildProcess::start(const Options& options) {
  std::vector<std::string> args = options.argv, env = environment_with(options.env_changes);
  std::vector<char*> arg_ptrs = pointers(args), env_ptrs = pointers(env);
  const int out_fd = ::open(options.stdout_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  const int err_fd = ::open(options.stderr_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  int in[2] = {-1, -1};
  const bool piped = options.stdin_pipe ? ::pipe2(in, O_CLOEXEC) == 0 : (in[0] = ::open("/dev/null", O_RDONLY | O_CLOEXEC)) >= 0;
  if (out_fd < 0 || err_fd < 0 || !piped) {
    const int err = errno;
    for (int fd : {out_fd, err_fd, in[0], in[1]}) {
      if (fd >= 0) ::close(fd);
    }
    return Error(ErrorKind::kIo, options.stdout_path.string(), "", "cannot set up the child's files: " + errno_text(err));
  }
  const pid_t parent = ::getpid();
  const pid_t child = ::fork();
  if (child == 0) {  // async-signal-safe calls only until execve
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(in[0], 0);
    ::dup2(out_fd, 1);
    ::dup2(err_fd, 2);
    ::close_range(3, ~0U, 0);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execve(arg_ptrs[0], arg_ptrs.data(), env_ptrs.data());
    static constexpr char kMessage[] = "ChildProcess: execve failed\n";
    (void)!::write(2, kMessage, sizeof kMessage - 1);
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(out_fd);
  ::close(err_fd);
  ::close(in[0]);
  if (child < 0) {
    if (in[1] >= 0) ::close(in[1]);
    return Error(ErrorKind::kIo, options.argv.at(0), "", "fork failed: " + errno_text(fork_errno));
  }
  return ChildProcess(child, in[1]);
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept : pid_(other.pid_), stdin_fd_(other.stdin_fd_) {
  other.pid_ = -1;
  other.stdin_fd_ = -1;
}

ChildProcess::~ChildProcess() { stop(); }

void ChildProcess::close_stdin() {
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
}

std::optional<int> ChildProcess::wait(std::chrono::milliseconds timeout) {
  if (pid_ < 0) return std::nullopt;
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (std::optional<int> code = try_reap(pid_)) {
      pid_ = -1;
      return code;
    }
    if (Clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void ChildProcess::stop() {
  close_stdin();
  if (pid_ < 0) return;
  ::kill(pid_, SIGTERM);
  if (wait(std::chrono::milliseconds(3000))) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
}

// --- NetnsStar

Result<NetnsStar> NetnsStar::create(const std::string& ip_tool, const std::string& prefix, int sites) {
  NetnsStar star(ip_tool, prefix);
  const std::string hub = prefix + "h";
  (void)run_command({ip_tool, "netns", "del", hub});  // a leftover of a crashed run with this pid
  if (CommandResult r = run_command({ip_tool, "netns", "add", hub}); r.exit_code != 0) {
    return Error(ErrorKind::kUnsupported, ip_tool + " netns add " + hub, "", "refused (needs root / CAP_NET_ADMIN): " + r.output);
  }
  star.namespaces_.push_back(hub);
  if (CommandResult r = run_command({ip_tool, "netns", "exec", hub, "true"}); r.exit_code != 0) {
    return Error(ErrorKind::kUnsupported, ip_tool + " netns exec " + hub, "", "refused (needs CAP_SYS_ADMIN): " + r.output);
  }
  // The first configuration inside a namespace is the CAP_NET_ADMIN probe (root without it may
  // still create namespaces).
  if (Status s = star.ip({"-n", hub, "link", "set", "lo", "up"}); !s) {
    return Error(ErrorKind::kUnsupported, s.error().source(), "", "refused (needs CAP_NET_ADMIN): " + s.error().what());
  }
  for (int k = 1; k <= sites; ++k) {
    const std::string site = prefix + "s" + std::to_string(k);
    const std::string hub_end = prefix + "v" + std::to_string(k) + "h", site_end = prefix + "v" + std::to_string(k) + "s";
    (void)run_command({ip_tool, "netns", "del", site});
    if (Status s = star.ip({"netns", "add", site}); !s) return s.error();
    star.namespaces_.push_back(site);
    if (Status s = star.ip({"link", "add", hub_end, "netns", hub, "type", "veth", "peer", "name", site_end, "netns", site}); !s) {
      return s.error();
    }
    star.veths_.push_back(hub_end);
    for (const std::vector<std::string>& args :
         std::vector<std::vector<std::string>>{{"-n", hub, "addr", "add", hub_address(k) + "/24", "dev", hub_end},
                                               {"-n", site, "addr", "add", site_address(k) + "/24", "dev", site_end},
                                               {"-n", hub, "link", "set", hub_end, "up"},
                                               {"-n", site, "link", "set", site_end, "up"},
                                               {"-n", site, "link", "set", "lo", "up"},
                                               {"-n", site, "route", "add", "default", "via", hub_address(k)}}) {
      if (Status s = star.ip(args); !s) return s.error();
    }
  }
  return star;
}

NetnsStar::NetnsStar(NetnsStar&& other) noexcept
    : ip_(std::move(other.ip_)), prefix_(std::move(other.prefix_)), namespaces_(std::move(other.namespaces_)), veths_(std::move(other.veths_)) {
  other.namespaces_.clear();
  other.veths_.clear();
}

NetnsStar::~NetnsStar() { destroy(); }

void NetnsStar::destroy() {
  if (!namespaces_.empty()) {
    for (const std::string& veth : veths_) (void)run_command({ip_, "-n", hub(), "link", "del", veth});
  }
  for (auto it = namespaces_.rbegin(); it != namespaces_.rend(); ++it) (void)run_command({ip_, "netns", "del", *it});
  veths_.clear();
  namespaces_.clear();
}

Status NetnsStar::ip(const std::vector<std::string>& args) const {
  std::vector<std::string> argv = {ip_};
  argv.insert(argv.end(), args.begin(), args.end());
  CommandResult r = run_command(argv);
  if (r.exit_code == 0) return Ok{};
  std::string command;
  for (const std::string& a : argv) command += (command.empty() ? "" : " ") + a;
  return Error(ErrorKind::kIo, command, "", "exit " + std::to_string(r.exit_code) + ": " + r.output);
}

Status NetnsStar::enable_forwarding() const {
  auto written = in_netns(hub(), [] {
    std::ofstream f("/proc/sys/net/ipv4/ip_forward");
    f << "1\n";
    f.close();
    return f ? Status(Ok{}) : Status(Error(ErrorKind::kIo, "/proc/sys/net/ipv4/ip_forward", "", "cannot write"));
  });
  if (!written) return written.error();
  return *written;
}

// --- probes

bool nats_greets_in_netns(const std::string& ns, int port) {
  auto greeted = in_netns(ns, [port] {
    const int fd = connect_loopback(port, 1000);
    if (fd < 0) return false;
    char buffer[5] = {};
    std::size_t got = 0;
    for (ssize_t n; got < sizeof buffer && (n = ::read(fd, buffer + got, sizeof buffer - got)) > 0;) got += static_cast<std::size_t>(n);
    ::close(fd);
    return got == sizeof buffer && std::string_view(buffer, sizeof buffer) == "INFO ";
  });
  return greeted && *greeted;
}

Result<std::string> http_get_in_netns(const std::string& ns, int port, const std::string& path) {
  const std::string source = "http://127.0.0.1:" + std::to_string(port) + path + " in " + ns;
  auto response = in_netns(ns, [&]() -> Result<std::string> {
    const int fd = connect_loopback(port, 2000);
    if (fd < 0) return Error(ErrorKind::kIo, source, "", "connect: " + errno_text(errno));
    const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
      ::close(fd);
      return Error(ErrorKind::kIo, source, "", "send: " + errno_text(errno));
    }
    std::string text;
    char buffer[4096];
    ssize_t n;
    while ((n = ::read(fd, buffer, sizeof buffer)) > 0) text.append(buffer, static_cast<std::size_t>(n));
    const int err = errno;
    ::close(fd);
    if (n < 0) return Error(ErrorKind::kIo, source, "", "read: " + errno_text(err));
    return text;
  });
  if (!response) return response.error();
  if (!*response) return response->error();
  const std::string& text = response->value();
  const std::size_t body = text.find("\r\n\r\n");
  if (text.compare(0, 12, "HTTP/1.0 200") != 0 && text.compare(0, 12, "HTTP/1.1 200") != 0) {
    return Error(ErrorKind::kIo, source, "", "expected status 200, got: " + text.substr(0, text.find('\r')));
  }
  return body == std::string::npos ? std::string() : text.substr(body + 4);
}

std::optional<std::uint64_t> json_number(std::string_view json, std::string_view key) {
  const std::string quoted = "\"" + std::string(key) + "\":";
  std::size_t at = json.find(quoted);
  if (at == std::string_view::npos) return std::nullopt;
  at += quoted.size();
  while (at < json.size() && json[at] == ' ') ++at;
  std::uint64_t value = 0;
  bool any = false;
  for (; at < json.size() && json[at] >= '0' && json[at] <= '9'; ++at, any = true) value = value * 10 + static_cast<std::uint64_t>(json[at] - '0');
  return any ? std::optional(value) : std::nullopt;
}

std::uint64_t json_sum(std::string_view json, std::string_view key) {
  const std::string quoted = "\"" + std::string(key) + "\":";
  std::uint64_t sum = 0;
  for (std::size_t at = json.find(quoted); at != std::string_view::npos; at = json.find(quoted, at + 1)) {
    sum += json_number(json.substr(at), key).value_or(0);
  }
  return sum;
}

std::optional<LeafLink> find_leaf(const std::string& leafz_json, const std::string& ip) {
  const std::size_t at = leafz_json.find("\"ip\": \"" + ip + "\"");
  if (at == std::string::npos) return std::nullopt;
  const std::size_t end = leafz_json.find("\"ip\":", at + 1);  // the next leaf, if any
  const std::string_view object = std::string_view(leafz_json).substr(at, end == std::string::npos ? std::string::npos : end - at);
  LeafLink link;
  link.in_msgs = json_number(object, "in_msgs").value_or(0);
  link.out_msgs = json_number(object, "out_msgs").value_or(0);
  if (const std::size_t list = object.find("\"subscriptions_list\""); list != std::string_view::npos) {
    link.subscriptions = std::string(object.substr(list, object.find(']', list) - list));
  }
  return link;
}

std::string file_tail(const std::filesystem::path& path, std::size_t bytes) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  return text.size() > bytes ? "..." + text.substr(text.size() - bytes) : text;
}

}  // namespace avateer::net::testing
