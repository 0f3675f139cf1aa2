// libFuzzer target: subjects of received messages are untrusted bytes. Whatever parses must
// rebuild to exactly the same subject; printable_subject must always give printable ASCII.
// Verdict: parse_channel_subject's.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/net/channel.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::string_view subject(reinterpret_cast<const char*>(input.data()), input.size());
  for (char c : avateer::net::printable_subject(subject)) {
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) std::abort();
  }
  auto channel = avateer::net::parse_channel_subject(subject);
  if (!channel) return channel.error();
  auto rebuilt = avateer::net::channel_subject(*channel);
  if (!rebuilt || *rebuilt != subject) std::abort();
  return avateer::Ok{};
}
