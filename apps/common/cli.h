// apps/common/cli.h — what every program's main shares, so that each is written once:
//   return fail(error);        "<program>: <message>" on stderr, then exit status 1
//   install_stop_signals();    SIGINT and SIGTERM set stop_requested() (and do nothing else)
//   while (!stop_requested().load()) ...
// <program> is the target's name (avateer-<name>), which avateer_program() in cmake/avateer.cmake
// passes as AVATEER_PROGRAM_NAME. Library code never prints; programs print through these.
#pragma once

#include <atomic>
#include <csignal>
#include <iostream>

#include "avateer/data_schema/result.h"

#ifndef AVATEER_PROGRAM_NAME
#error "AVATEER_PROGRAM_NAME is defined by avateer_program() for every program"
#endif

namespace avateer::apps {

// "<program>: <message>" on stderr; returns 1, the exit status of a run that failed.
inline int fail(const Error& e) {
  std::cerr << AVATEER_PROGRAM_NAME << ": " << e.message() << "\n";
  return 1;
}

// The flag a stop signal sets; one per program (an inline function's static).
inline std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

// SIGINT and SIGTERM ask the running command to end: the handler only stores into the flag.
inline void install_stop_signals() {
  auto handler = [](int) { stop_requested().store(true); };
  std::signal(SIGINT, handler);
  std::signal(SIGTERM, handler);
}

}  // namespace avateer::apps
