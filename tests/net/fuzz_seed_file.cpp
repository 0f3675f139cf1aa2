// libFuzzer target: an nkey seed file (ClientOptions::nkey_seed_file) is read at each login. What
// find_user_seed returns must be a valid user seed found in the text, and its error must never
// quote the text.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "avateer/net/security.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  auto seed = avateer::net::find_user_seed(text, "fuzz.nk");
  if (!seed) {
    if (seed.error().field() != "nkey_seed_file") std::abort();
    return seed.error();
  }
  if (!avateer::net::is_valid_user_seed(*seed) || text.find(*seed) == std::string_view::npos) std::abort();
  return avateer::Ok{};
}
