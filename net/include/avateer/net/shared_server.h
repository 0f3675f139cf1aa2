// avateer/net/shared_server.h — the embedded default: programs on one machine that were given no
// NATS URL share one private nats-server (Debian's) on loopback.
//
//   Result<SharedServer> shared = SharedServer::join();     // starts it, or joins the running one
//   Result<Client> c = Client::connect(shared->url());
//   ...                                                     // ~SharedServer: the last one out stops it
//
// How: a per-user runtime folder (default_runtime_dir()) holds `nats-shared.state`, written
// atomically, which names the server's URL, its pid and the pids of the programs using it, and
// `nats-shared.lock`, flock()ed while a program joins or leaves. The first program starts a
// LocalServer on a free port (stop_with_parent off, released so that it outlives its starter) and
// writes the state; later ones find the server alive (its pid exists and its port greets like a
// NATS server), add themselves and use its URL. Leaving removes the program from the list; the
// last one stops the server (SIGTERM, then SIGKILL after the stop timeout) and removes the state.
// Programs that died without leaving (kill -9) are pruned from the list whenever another joins or
// leaves, so a crash never keeps the server alive forever; a server that died is replaced by the
// next program that joins.
//
// The state file, version 1, is text, one `key value` per line:
//   avateer-shared-nats 1
//   url nats://127.0.0.1:40123
//   pid 12345
//   work_dir /run/user/1000/avateer/nats
//   member 12346
//   member 12347
// parse_shared_state() reads it as untrusted bytes (fuzzed: fuzz target shared_state).
//
// Thread safety: a SharedServer is one program's membership; use it from one thread.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/net/server.h"

namespace avateer::net {

// $XDG_RUNTIME_DIR/avateer when that variable names a folder, else <temp>/avateer-<uid>.
std::filesystem::path default_runtime_dir();

struct SharedState {
  std::string url;                 // nats://127.0.0.1:<port>
  int pid = 0;                     // the server's
  std::filesystem::path work_dir;  // its config and log
  std::vector<int> members;        // programs using it
  bool operator==(const SharedState&) const = default;
};

Result<SharedState> parse_shared_state(std::string_view text, const std::string& source);
std::string format_shared_state(const SharedState& s);

struct SharedServerOptions {
  std::filesystem::path runtime_dir;  // empty: default_runtime_dir()
  LocalServerOptions server;          // for the program that starts it (port and work_dir are set here)
};

class SharedServer {
 public:
  // Joins the shared server, starting it when there is none (or the one named died). Fails (kIo)
  // when the runtime folder cannot be made or locked, or the server cannot start.
  static Result<SharedServer> join(const SharedServerOptions& options = {});

  SharedServer(SharedServer&&) noexcept;
  SharedServer& operator=(SharedServer&&) noexcept;
  SharedServer(const SharedServer&) = delete;
  SharedServer& operator=(const SharedServer&) = delete;
  ~SharedServer();  // leave(), errors ignored

  const std::string& url() const;
  int server_pid() const;
  bool started_it() const;  // this program started the server
  const std::filesystem::path& state_path() const;
  // Leaves now (idempotent); the last member stops the server.
  Status leave();

  struct State;

 private:
  explicit SharedServer(std::unique_ptr<State> s);
  std::unique_ptr<State> state_;
};

}  // namespace avateer::net
