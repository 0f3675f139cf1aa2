// Private: what a Client owns, and what it shares with libnats's connection callbacks.
//
// Lifetime of ConnectionEvents: libnats holds a raw pointer to it (the callbacks' closure) until
// it has run the connection's closed callback, which is always its last one. So the events live
// in a shared_ptr held by Client::Impl and by `library_ref`, a reference to themselves that
// on_closed releases. ~Impl waits (bounded) for that callback, then disables the user's on_event.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "avateer/net/client.h"
#include "nats_util.h"
#include "subscription_state.h"

namespace avateer::net {
namespace detail {

struct ConnectionEvents {
  std::string url;  // as given to connect()
  std::function<void(const ConnectionEvent&)> on_event;
  ReconnectOptions reconnect;
  std::filesystem::path nkey_seed_file;  // empty: no nkey login
  std::atomic<int> zero_signatures{0};   // nonces sign_server_nonce() refused to sign

  std::mutex mu;        // held while on_event runs
  bool enabled = true;  // under mu
  bool closed = false;  // under mu: on_closed has run
  std::condition_variable closed_cv;
  std::atomic<std::thread::id> dispatching_thread;  // the thread inside on_event, if any
  std::shared_ptr<ConnectionEvents> library_ref;    // these events, until on_closed

  std::mutex rng_mu;
  std::minstd_rand rng;  // reconnect jitter

  // Calls on_event (if enabled) under mu.
  void emit(const ConnectionEvent& event);
  // reconnect_delay() plus jitter, in milliseconds.
  std::int64_t next_reconnect_delay(int pass);
};

// The seed in an nkey seed file (kIo naming the file, kInvalid or kTooLarge; never quotes it).
Result<std::string> read_user_seed_file(const std::filesystem::path& path);

// libnats's signature handler for an nkey login (nkey_login.cpp); closure = ConnectionEvents*,
// whose nkey_seed_file is read at each call. Refuses a signature that begins with a zero byte,
// which libnats 3.4 would send as none, and counts it in zero_signatures.
extern "C" natsStatus sign_server_nonce(char** custom_error, unsigned char** signature, int* length, const char* nonce, void* closure) noexcept;

}  // namespace detail

struct Client::Impl {
  natsConnection* nc = nullptr;
  std::string url;
  std::shared_ptr<detail::ConnectionEvents> events;
  ~Impl();  // closes and destroys the connection
};

}  // namespace avateer::net
