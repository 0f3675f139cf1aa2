// avateer/net/server.h — a private nats-server on loopback, started and stopped by this process.
//
// `LocalServer` runs Debian's `nats-server` binary as a child process bound to 127.0.0.1, on a
// port the server picks itself (`port: -1`; the port is read back from the server's ports file,
// `--ports_file_dir`), or on a port you choose. It is the "one machine" setup of DESIGN.md: the
// program that needs a server starts one, and the server dies with it.
//
//   Result<LocalServer> server = LocalServer::start();          // nats-server found on PATH
//   if (!server) return fail(server.error());                    // e.g. no binary, bad port
//   Result<Client> c = Client::connect(server->url());           // "nats://127.0.0.1:40123"
//   ...
//   // ~LocalServer: SIGTERM, then SIGKILL after stop_timeout; the work folder is removed.
//
// Start-up: start() writes `nats-server.conf` into a work folder (a fresh temp folder unless
// options.work_dir is given), spawns the server with its stdout and stderr appended to
// `nats-server.log` there, and returns once a TCP connection to the port receives the server's
// `INFO` greeting — or fails after options.start_timeout, with the end of the log in the error.
//
// Ownership: a LocalServer owns the child process and (when it made it) the work folder. It is
// movable, not copyable; a moved-from LocalServer owns nothing and may only be assigned to or
// destroyed.
// Thread safety: one LocalServer may be used from one thread at a time; distinct LocalServers are
// independent. The child is reaped with waitpid() on its own PID only, so the program must not
// ignore SIGCHLD or reap children with waitpid(-1, ...).
// Linux: with options.stop_with_parent the child gets SIGKILL when the *thread* that started it
// exits (prctl PR_SET_PDEATHSIG), so a crashed or killed program leaves no server behind. Start
// the server from a thread that outlives it (normally main), or turn the option off.
//
// Failures: every function that can fail returns an Error naming the executable or the URL.
// kIo: spawn, fork, socket or file errors and timeouts; kInvalid: bad options.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "avateer/data_schema/result.h"

namespace avateer::net {

struct LocalServerOptions {
  // The nats-server binary. Empty: "nats-server" looked up on $PATH, then in /usr/sbin,
  // /usr/local/sbin, /usr/local/bin and /usr/bin (Debian installs it in /usr/sbin).
  std::filesystem::path executable;
  // The client port. 0: the server picks a free one (no collisions between parallel tests).
  int port = 0;
  // The largest message the server accepts, in bytes. 0: the server's default (1 MiB).
  // nats-server refuses more than 64 MiB.
  std::size_t max_payload_bytes = 0;
  // How long start() and restart() wait for the server to greet a client.
  std::chrono::milliseconds start_timeout{5000};
  // How long stop() waits after SIGTERM before it sends SIGKILL.
  std::chrono::milliseconds stop_timeout{2000};
  // Where the config, the log and the ports file go. Empty: a fresh folder under the system temp
  // folder, removed when the LocalServer is destroyed. A given folder is created if needed and
  // kept.
  std::filesystem::path work_dir;
  // Kill the server when the thread that started it dies (Linux; see above).
  bool stop_with_parent = true;
  // Pass -D (debug logging) to the server.
  bool debug_log = false;
  // nats-server config text appended verbatim to the generated nats-server.conf (after host,
  // port and max_payload), e.g. the authorization and tls blocks of format_nats_auth_config()
  // (security.h). Not checked here: a config the server refuses makes start() fail, quoting the
  // log. With a tls block, url() stays "nats://..." and clients set ClientOptions::tls. The
  // config file is made owner-only (0600) before it is written, as it may hold passwords.
  std::string extra_config;
};

class LocalServer {
 public:
  // Starts a server and waits until it accepts clients. Fails when the binary is missing, the
  // options are invalid, the process exits early (e.g. the chosen port is in use: the error
  // quotes the log) or it does not greet within start_timeout (the process is then killed).
  static Result<LocalServer> start(const LocalServerOptions& options = {});

  LocalServer(LocalServer&&) noexcept;
  LocalServer& operator=(LocalServer&&) noexcept;  // stops the server this one held first
  LocalServer(const LocalServer&) = delete;
  LocalServer& operator=(const LocalServer&) = delete;
  ~LocalServer();  // stop(), then removes the work folder if start() made it

  // "nats://127.0.0.1:<port>". Stays the same across stop() and restart().
  const std::string& url() const;
  int port() const;
  // The server's process id while it runs (or until it is reaped), -1 after stop() or kill().
  int pid() const;
  // Whether the child process is still alive (it may have exited on its own).
  bool running() const;

  const std::filesystem::path& work_dir() const;
  const std::filesystem::path& log_path() const;  // work_dir() / "nats-server.log"
  // The log so far (stdout and stderr of every run, appended). Fails when it cannot be read.
  Result<std::string> read_log() const;

  // A graceful stop: SIGTERM, wait up to stop_timeout, then SIGKILL; always reaps the child.
  // Does nothing when already stopped. Fails only when waitpid() itself fails.
  Status stop();
  // Simulates a crash: SIGKILL now, then reap. Clients see their connection drop.
  void kill();
  // Starts the server again on the same port with the same options (after stop() or kill(),
  // e.g. to test reconnection). Fails like start(), e.g. when another process took the port.
  Status restart();
  // Lets go of the server: it keeps running after this LocalServer is destroyed, with its work
  // folder (config and log), and someone else must stop it by its pid (shared_server.h does).
  // Start it with stop_with_parent = false, or it still dies with the starting thread. Returns the
  // pid (-1 when not running); the LocalServer then owns nothing.
  int release();

 private:
  struct Impl;
  explicit LocalServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The nats-server binary start() would use for `executable` (see LocalServerOptions), or an
// Error (kIo) listing where it looked.
Result<std::filesystem::path> find_nats_server(const std::filesystem::path& executable = {});

// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0, then released). Another
// process may take it before you do: prefer LocalServerOptions::port = 0, and retry on collision.
Result<int> pick_free_port();

}  // namespace avateer::net
