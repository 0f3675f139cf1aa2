// libFuzzer target "shared_state": the shared nats-server's state file parser
// (net/shared_server.h) on untrusted bytes. Whatever it accepts must format and parse back equal.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/net/shared_server.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto s = avateer::net::parse_shared_state(text, "fuzz");
  if (!s) return 0;
  auto again = avateer::net::parse_shared_state(avateer::net::format_shared_state(*s), "fuzz");
  if (!again || !(*again == *s)) std::abort();
  return 0;
}
