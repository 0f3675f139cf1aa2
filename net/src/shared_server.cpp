// The shared local nats-server (shared_server.h).
#include "avateer/net/shared_server.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <thread>

#include "avateer/data_schema/files.h"
#include "socket_util.h"

namespace avateer::net {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kMagic = "avateer-shared-nats";
constexpr std::size_t kMaxStateBytes = 64 * 1024;
constexpr std::size_t kMaxMembers = 4096;

Error io_error(const std::string& source, const std::string& what) { return Error(ErrorKind::kIo, source, "", what); }

// An exclusive flock() on a file, held while the object lives.
class FileLock {
 public:
  static Result<FileLock> take(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (fd < 0) return io_error(path.string(), "cannot open the lock file: " + std::string(std::strerror(errno)));
    while (::flock(fd, LOCK_EX) != 0) {
      if (errno != EINTR) {
        ::close(fd);
        return io_error(path.string(), "cannot lock: " + std::string(std::strerror(errno)));
      }
    }
    return FileLock(fd);
  }
  FileLock(FileLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  FileLock& operator=(FileLock&&) = delete;
  ~FileLock() {
    if (fd_ >= 0) {
      ::flock(fd_, LOCK_UN);
      ::close(fd_);
    }
  }

 private:
  explicit FileLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

// Alive and not a zombie (/proc/<pid>/stat's state is not 'Z').
bool pid_alive(int pid) {
  if (pid <= 0) return false;
  if (::kill(pid, 0) != 0 && errno != EPERM) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;  // no /proc: trust kill()
  const std::size_t paren = line.rfind(')');
  return !(paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z');
}

int port_of(const std::string& url) {
  const std::size_t colon = url.rfind(':');
  if (colon == std::string::npos) return 0;
  int port = 0;
  const char* b = url.data() + colon + 1;
  auto [p, ec] = std::from_chars(b, url.data() + url.size(), port);
  return ec == std::errc() && p == url.data() + url.size() && port > 0 && port < 65536 ? port : 0;
}

bool server_answers(const SharedState& s) {
  const int port = port_of(s.url);
  return pid_alive(s.pid) && port > 0 && detail::probe_nats_greeting(port, std::chrono::milliseconds(1000));
}

void prune(SharedState& s) {
  s.members.erase(std::remove_if(s.members.begin(), s.members.end(), [](int m) { return !pid_alive(m); }), s.members.end());
}

Result<std::optional<SharedState>> read_state(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::optional<SharedState>();
  auto text = schema::read_file(path, kMaxStateBytes);
  if (!text) return text.error();
  auto s = parse_shared_state(*text, path.string());
  if (!s) return std::optional<SharedState>();  // a damaged state is replaced, never trusted
  return std::optional<SharedState>(std::move(*s));
}

// SIGTERM, wait (reaping it if it is our child), SIGKILL after `timeout`.
void stop_pid(int pid, std::chrono::milliseconds timeout) {
  if (!pid_alive(pid)) return;
  ::kill(pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    (void)::waitpid(pid, &status, WNOHANG);
    if (!pid_alive(pid)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  (void)::waitpid(pid, &status, WNOHANG);
}

}  // namespace

fs::path default_runtime_dir() {
  std::error_code ec;
  if (const char* xdg = std::getenv("XDG_RUNTIME_DIR"); xdg && *xdg && fs::is_directory(xdg, ec)) {
    return fs::path(xdg) / "avateer";
  }
  return fs::temp_directory_path(ec) / ("avateer-" + std::to_string(::getuid()));
}

Result<SharedState> parse_shared_state(std::string_view text, const std::string& source) {
  if (text.size() > kMaxStateBytes) return Error(ErrorKind::kTooLarge, source, "", "over 64 KiB");
  SharedState s;
  bool magic = false;
  std::size_t start = 0;
  int line_no = 0;
  auto number = [&](std::string_view v, const char* field) -> Result<int> {
    int n = 0;
    auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || p != v.data() + v.size() || n <= 0) {
      return Error(ErrorKind::kInvalid, source + ":" + std::to_string(line_no), field, "expected a positive whole number");
    }
    return n;
  };
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::size_t space = line.find(' ');
    if (space == std::string_view::npos) return Error(ErrorKind::kParse, source + ":" + std::to_string(line_no), "", "expected `key value`");
    const std::string_view key = line.substr(0, space), value = line.substr(space + 1);
    if (line_no == 1) {
      if (key != kMagic || value != "1") return Error(ErrorKind::kVersion, source, "format", "not an avateer-shared-nats 1 file");
      magic = true;
    } else if (key == "url") {
      if (!value.starts_with("nats://") || value.size() > 256) return Error(ErrorKind::kInvalid, source, "url", "expected nats://host:port");
      s.url = std::string(value);
    } else if (key == "pid") {
      auto n = number(value, "pid");
      if (!n) return n.error();
      s.pid = *n;
    } else if (key == "work_dir") {
      s.work_dir = std::string(value);
    } else if (key == "member") {
      auto n = number(value, "member");
      if (!n) return n.error();
      if (s.members.size() >= kMaxMembers) return Error(ErrorKind::kTooLarge, source, "member", "more than 4096 members");
      s.members.push_back(*n);
    } else {
      return Error(ErrorKind::kInvalid, source + ":" + std::to_string(line_no), std::string(key.substr(0, 40)), "unknown key");
    }
  }
  if (!magic) return Error(ErrorKind::kParse, source, "format", "empty");
  if (s.url.empty() || port_of(s.url) == 0) return Error(ErrorKind::kInvalid, source, "url", "missing or without a port");
  if (s.pid <= 0) return Error(ErrorKind::kInvalid, source, "pid", "missing");
  return s;
}

std::string format_shared_state(const SharedState& s) {
  std::string out = std::string(kMagic) + " 1\nurl " + s.url + "\npid " + std::to_string(s.pid) + "\n";
  if (!s.work_dir.empty()) out += "work_dir " + s.work_dir.string() + "\n";
  for (int m : s.members) out += "member " + std::to_string(m) + "\n";
  return out;
}

struct SharedServer::State {
  fs::path dir, state_path, lock_path;
  std::string url;
  int server_pid = -1;
  bool started = false;
  bool left = false;
  std::chrono::milliseconds stop_timeout{2000};
};

SharedServer::SharedServer(std::unique_ptr<State> s) : state_(std::move(s)) {}
SharedServer::SharedServer(SharedServer&&) noexcept = default;
SharedServer& SharedServer::operator=(SharedServer&& o) noexcept {
  if (this != &o) {
    (void)leave();
    state_ = std::move(o.state_);
  }
  return *this;
}
SharedServer::~SharedServer() { (void)leave(); }

const std::string& SharedServer::url() const { return state_->url; }
int SharedServer::server_pid() const { return state_->server_pid; }
bool SharedServer::started_it() const { return state_->started; }
const fs::path& SharedServer::state_path() const { return state_->state_path; }

Result<SharedServer> SharedServer::join(const SharedServerOptions& options) {
  auto st = std::make_unique<State>();
  st->dir = options.runtime_dir.empty() ? default_runtime_dir() : options.runtime_dir;
  st->state_path = st->dir / "nats-shared.state";
  st->lock_path = st->dir / "nats-shared.lock";
  st->stop_timeout = options.server.stop_timeout;
  std::error_code ec;
  fs::create_directories(st->dir, ec);
  if (ec) return io_error(st->dir.string(), "cannot make the runtime folder: " + ec.message());
  fs::permissions(st->dir, fs::perms::owner_all, fs::perm_options::replace, ec);
  // The folder must be ours alone (a /tmp fallback could have been made by another user first:
  // then its state file would choose our server URL and the pids we signal).
  struct stat info {};
  if (::lstat(st->dir.c_str(), &info) != 0 || !S_ISDIR(info.st_mode) || info.st_uid != ::getuid() || (info.st_mode & 077) != 0) {
    return io_error(st->dir.string(), "the runtime folder is not a private folder of this user (owner and mode 0700 expected)");
  }
  auto lock = FileLock::take(st->lock_path);
  if (!lock) return lock.error();
  auto existing = read_state(st->state_path);
  if (!existing) return existing.error();
  SharedState s;
  if (*existing && server_answers(**existing)) {
    s = **existing;
    prune(s);
  } else {
    LocalServerOptions o = options.server;
    o.port = 0;
    o.stop_with_parent = false;
    o.work_dir = st->dir / "nats";
    auto server = LocalServer::start(o);
    if (!server) return server.error();
    s.url = server->url();
    s.work_dir = o.work_dir;
    s.pid = server->release();
    st->started = true;
  }
  s.members.push_back(static_cast<int>(::getpid()));
  if (Status w = schema::write_file_atomic(st->state_path, format_shared_state(s)); !w) {
    if (st->started) stop_pid(s.pid, st->stop_timeout);
    return w.error();
  }
  st->url = s.url;
  st->server_pid = s.pid;
  return SharedServer(std::move(st));
}

Status SharedServer::leave() {
  if (!state_ || state_->left) return Ok{};
  state_->left = true;
  auto lock = FileLock::take(state_->lock_path);
  if (!lock) return lock.error();
  auto existing = read_state(state_->state_path);
  if (!existing) return existing.error();
  if (!*existing || (*existing)->pid != state_->server_pid) return Ok{};  // replaced: not ours to stop
  SharedState s = **existing;
  const int me = static_cast<int>(::getpid());
  // One entry per membership: a program may join more than once (tests do).
  if (auto it = std::find(s.members.begin(), s.members.end(), me); it != s.members.end()) s.members.erase(it);
  prune(s);
  if (!s.members.empty()) return schema::write_file_atomic(state_->state_path, format_shared_state(s));
  stop_pid(s.pid, state_->stop_timeout);
  std::error_code ec;
  fs::remove(state_->state_path, ec);
  if (s.work_dir == state_->dir / "nats") fs::remove_all(s.work_dir, ec);  // only the folder join() made
  return Ok{};
}

}  // namespace avateer::net
