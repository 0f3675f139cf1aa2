// LocalServer: nats-server as a child process (fork + execv), readiness by its INFO greeting.
#include "avateer/net/server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "socket_util.h"

namespace avateer::net {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kMaxPayloadLimit = 64 << 20;  // nats-server refuses more
constexpr auto kPollInterval = std::chrono::milliseconds(5);
constexpr std::size_t kLogTailBytes = 1500;
constexpr const char* kServerName = "nats-server";
constexpr const char* kFallbackDirs[] = {"/usr/sbin", "/usr/local/sbin", "/usr/local/bin", "/usr/bin"};

Error io_error(std::string source, std::string what) { return Error(ErrorKind::kIo, std::move(source), "", std::move(what)); }

std::string errno_text(int err) { return std::string(std::strerror(err)); }

bool is_executable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::string read_file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string tail(const std::string& s, std::size_t n) { return s.size() <= n ? s : "..." + s.substr(s.size() - n); }

// The port in a ports file: {"nats":["nats://127.0.0.1:46797"]}, or "tls://..." when the config
// has a tls block.
int port_from_ports_file(const std::string& text) {
  std::size_t at = text.find("nats://");
  std::size_t scheme = 7;
  if (at == std::string::npos) {
    at = text.find("tls://");
    scheme = 6;
  }
  if (at == std::string::npos) return 0;
  const std::size_t end = text.find('"', at);
  const std::size_t colon = text.rfind(':', end);
  if (end == std::string::npos || colon == std::string::npos || colon < at + scheme) return 0;
  int port = 0;
  for (std::size_t i = colon + 1; i < end; ++i) {
    if (text[i] < '0' || text[i] > '9') return 0;
    port = port * 10 + (text[i] - '0');
    if (port > 65535) return 0;
  }
  return port;
}

// waitpid(pid, WNOHANG) without EINTR: true when the child is gone (reaped now, or not ours).
bool reap_if_exited(int pid, int* status_out) {
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      if (status_out) *status_out = status;
      return true;
    }
    if (r == 0) return false;
    if (errno == EINTR) continue;
    return true;  // ECHILD: someone else reaped it; it is not running
  }
}

void reap_blocking(int pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

std::string describe_exit(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status));
  return "stopped";
}

}  // namespace

struct LocalServer::Impl {
  LocalServerOptions options;
  fs::path executable;
  fs::path work_dir;
  fs::path log_path;
  fs::path config_path;
  bool owns_work_dir = false;
  int port = 0;
  std::string url;
  int pid = -1;

  ~Impl() {
    (void)stop();
    if (owns_work_dir && !work_dir.empty()) {
      std::error_code ec;
      fs::remove_all(work_dir, ec);
    }
  }

  Status write_config() {
    {  // owner-only before anything is written: extra_config may hold passwords
      std::ofstream touch(config_path, std::ios::app);
    }
    std::error_code perms_ec;
    fs::permissions(config_path, fs::perms::owner_read | fs::perms::owner_write, perms_ec);
    std::ofstream out(config_path, std::ios::trunc);
    out << "# Written by avateer::net::LocalServer; rewritten at every start.\n"
        << "host: \"127.0.0.1\"\n"
        << "port: " << (port > 0 ? port : -1) << "\n";
    if (options.max_payload_bytes > 0) out << "max_payload: " << options.max_payload_bytes << "\n";
    if (!options.extra_config.empty()) {
      out << options.extra_config;
      if (options.extra_config.back() != '\n') out << "\n";
    }
    out.close();
    if (!out) return io_error(config_path.string(), "cannot write the server config");
    return Ok{};
  }

  // fork + execv. A CLOEXEC pipe reports an exec failure's errno to the parent.
  Status spawn() {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(work_dir, ec)) {  // ports files of killed servers
      std::error_code ignored;
      if (e.path().extension() == ".ports") fs::remove(e.path(), ignored);
    }
    std::vector<std::string> args = {executable.string(), "-c", config_path.string(), "--ports_file_dir", work_dir.string()};
    if (options.debug_log) args.emplace_back("-D");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) return io_error(log_path.string(), "cannot open the server log: " + errno_text(errno));
    const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    int report[2];
    if (null_fd < 0 || ::pipe2(report, O_CLOEXEC) != 0) {
      const int err = errno;
      ::close(log_fd);
      if (null_fd >= 0) ::close(null_fd);
      return io_error(executable.string(), "cannot set up the child's files: " + errno_text(err));
    }
    rlimit files{};
    const int max_fd = ::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < 65536 ? static_cast<int>(files.rlim_cur) : 65536;
    const pid_t parent = ::getpid();
    const bool die_with_parent = options.stop_with_parent;

    const pid_t child = ::fork();
    if (child == 0) {
      // Only async-signal-safe calls from here to execv: the parent may have other threads.
      if (die_with_parent) {
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) ::_exit(127);
      } else {
        ::setsid();  // its own session: Ctrl+C in the starter's terminal does not reach it
      }
      ::dup2(null_fd, 0);
      ::dup2(log_fd, 1);
      ::dup2(log_fd, 2);
      // Close every other inherited descriptor (libnats sockets may lack FD_CLOEXEC).
      const unsigned keep = static_cast<unsigned>(report[1]);
      const bool closed_range = (keep == 3 || ::close_range(3, keep - 1, 0) == 0) && ::close_range(keep + 1, ~0U, 0) == 0;
      if (!closed_range) {
        for (int fd = 3; fd < max_fd; ++fd) {
          if (fd != report[1]) ::close(fd);
        }
      }
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGPIPE}) ::signal(sig, SIG_DFL);
      ::execv(argv[0], argv.data());
      const int err = errno;
      (void)!::write(report[1], &err, sizeof err);
      ::_exit(127);
    }
    const int fork_errno = errno;
    ::close(log_fd);
    ::close(null_fd);
    ::close(report[1]);
    if (child < 0) {
      ::close(report[0]);
      return io_error(executable.string(), "fork failed: " + errno_text(fork_errno));
    }
    int exec_errno = 0;
    ssize_t n;
    while ((n = ::read(report[0], &exec_errno, sizeof exec_errno)) < 0 && errno == EINTR) {
    }
    ::close(report[0]);
    if (n > 0) {
      reap_blocking(child);
      return io_error(executable.string(), "cannot execute: " + errno_text(exec_errno));
    }
    pid = child;
    return Ok{};
  }

  // The port from the ports file nats-server writes once it listens.
  int read_port_file() const {
    const std::string suffix = "_" + std::to_string(pid) + ".ports";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(work_dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        return port_from_ports_file(read_file_text(e.path()));
      }
    }
    return 0;
  }

  Status wait_ready() {
    const auto deadline = Clock::now() + options.start_timeout;
    int known_port = 0;
    for (;;) {
      int status = 0;
      if (reap_if_exited(pid, &status)) {
        pid = -1;
        return io_error(executable.string(), "nats-server " + describe_exit(status) + " during start-up; its log (" + log_path.string() +
                                                 ") ends: " + tail(read_file_text(log_path), kLogTailBytes));
      }
      if (known_port == 0) known_port = read_port_file();
      if (known_port > 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        if (detail::probe_nats_greeting(known_port, std::min(left, std::chrono::milliseconds(250)))) {
          port = known_port;
          url = "nats://127.0.0.1:" + std::to_string(port);
          return Ok{};
        }
      }
      if (Clock::now() >= deadline) {
        kill_now();
        return io_error(executable.string(), "nats-server did not accept clients within " + std::to_string(options.start_timeout.count()) +
                                                 " ms; its log (" + log_path.string() + ") ends: " + tail(read_file_text(log_path), kLogTailBytes));
      }
      std::this_thread::sleep_for(kPollInterval);
    }
  }

  Status launch() {
    if (Status s = write_config(); !s) return s;
    if (Status s = spawn(); !s) return s;
    return wait_ready();
  }

  Status stop() {
    if (pid < 0) return Ok{};
    if (reap_if_exited(pid, nullptr)) {
      pid = -1;
      return Ok{};
    }
    ::kill(pid, SIGTERM);
    const auto deadline = Clock::now() + options.stop_timeout;
    while (Clock::now() < deadline) {
      if (reap_if_exited(pid, nullptr)) {
        pid = -1;
        return Ok{};
      }
      std::this_thread::sleep_for(kPollInterval);
    }
    kill_now();
    return Ok{};
  }

  void kill_now() {
    if (pid < 0) return;
    ::kill(pid, SIGKILL);
    reap_blocking(pid);
    pid = -1;
  }
};

Result<fs::path> find_nats_server(const fs::path& executable) {
  const fs::path name = executable.empty() ? fs::path(kServerName) : executable;
  if (name.has_parent_path()) {
    if (is_executable_file(name)) return name;
    return io_error(name.string(), "not an executable file");
  }
  std::string looked;
  const char* path_env = std::getenv("PATH");
  std::vector<fs::path> dirs;
  if (path_env) {
    std::string_view rest(path_env);
    while (!rest.empty()) {
      const std::size_t colon = rest.find(':');
      const std::string_view dir = rest.substr(0, colon);
      if (!dir.empty()) dirs.emplace_back(std::string(dir));
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  for (const char* d : kFallbackDirs) dirs.emplace_back(d);
  for (const fs::path& d : dirs) {
    const fs::path candidate = d / name;
    if (is_executable_file(candidate)) return candidate;
    looked += (looked.empty() ? "" : ":") + d.string();
  }
  return io_error(name.string(), "not found on PATH nor in the usual sbin folders (looked in " + looked + ")");
}

Result<int> pick_free_port() { return detail::bind_ephemeral_port(); }

Result<LocalServer> LocalServer::start(const LocalServerOptions& options) {
  if (options.port < 0 || options.port > 65535) {
    return Error(ErrorKind::kInvalid, "LocalServerOptions", "port", "expected 0 (any) or 1..65535, found " + std::to_string(options.port));
  }
  if (options.max_payload_bytes > static_cast<std::size_t>(kMaxPayloadLimit)) {
    return Error(ErrorKind::kInvalid, "LocalServerOptions", "max_payload_bytes",
                 "nats-server accepts at most " + std::to_string(kMaxPayloadLimit) + ", found " + std::to_string(options.max_payload_bytes));
  }
  if (options.start_timeout.count() <= 0 || options.stop_timeout.count() < 0) {
    return Error(ErrorKind::kInvalid, "LocalServerOptions", "start_timeout", "expected a positive start_timeout and a non-negative stop_timeout");
  }
  Result<fs::path> exe = find_nats_server(options.executable);
  if (!exe) return exe.error();

  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->executable = exe.value();
  impl->port = options.port;
  if (options.work_dir.empty()) {
    std::error_code ec;
    const fs::path tmp = fs::temp_directory_path(ec);
    if (ec) return io_error("temp folder", "no usable temp folder: " + ec.message());
    std::string templ = (tmp / "avateer-nats-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) return io_error(templ, "cannot make a temp folder: " + errno_text(errno));
    impl->work_dir = templ;
    impl->owns_work_dir = true;
  } else {
    std::error_code ec;
    fs::create_directories(options.work_dir, ec);
    if (ec) return io_error(options.work_dir.string(), "cannot create the work folder: " + ec.message());
    impl->work_dir = options.work_dir;
  }
  impl->log_path = impl->work_dir / "nats-server.log";
  impl->config_path = impl->work_dir / "nats-server.conf";
  if (Status s = impl->launch(); !s) return s.error();
  return LocalServer(std::move(impl));
}

LocalServer::LocalServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LocalServer::LocalServer(LocalServer&&) noexcept = default;
LocalServer& LocalServer::operator=(LocalServer&&) noexcept = default;
LocalServer::~LocalServer() = default;

const std::string& LocalServer::url() const { return impl_->url; }
int LocalServer::port() const { return impl_ ? impl_->port : 0; }
int LocalServer::pid() const { return impl_ ? impl_->pid : -1; }

bool LocalServer::running() const {
  if (!impl_ || impl_->pid < 0) return false;
  if (reap_if_exited(impl_->pid, nullptr)) {
    impl_->pid = -1;
    return false;
  }
  return true;
}

const fs::path& LocalServer::work_dir() const { return impl_->work_dir; }
const fs::path& LocalServer::log_path() const { return impl_->log_path; }

Result<std::string> LocalServer::read_log() const {
  std::ifstream in(impl_->log_path, std::ios::binary);
  if (!in) return io_error(impl_->log_path.string(), "cannot read the server log");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Status LocalServer::stop() { return impl_ ? impl_->stop() : Status(Ok{}); }

void LocalServer::kill() {
  if (impl_) impl_->kill_now();
}

int LocalServer::release() {
  if (!impl_ || !running()) return -1;
  const int pid = impl_->pid;
  impl_->pid = -1;
  impl_->owns_work_dir = false;
  return pid;
}

Status LocalServer::restart() {
  if (!impl_) return Error(ErrorKind::kInvalid, "LocalServer", "", "restart() on a moved-from LocalServer");
  if (running()) return Error(ErrorKind::kInvalid, impl_->url, "", "restart() while the server is still running (stop() or kill() it first)");
  return impl_->launch();
}

}  // namespace avateer::net
