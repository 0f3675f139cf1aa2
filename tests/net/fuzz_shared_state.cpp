// libFuzzer target "shared_state": the shared nats-server's state file parser
// (net/shared_server.h) on untrusted bytes. Whatever it accepts must format and parse back equal.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/net/shared_server.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  auto s = avateer::net::parse_shared_state(text, "fuzz");
  if (!s) return s.error();
  auto again = avateer::net::parse_shared_state(avateer::net::format_shared_state(*s), "fuzz");
  if (!again || !(*again == *s)) std::abort();
  return avateer::Ok{};
}
