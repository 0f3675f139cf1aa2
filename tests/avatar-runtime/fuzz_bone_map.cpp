// libFuzzer target for the bone-map parser (parse_bone_map), registered as `bone_map`; seed corpus
// fuzz/corpus/bone_map/ (the repo's bone-maps/ and a few broken ones).
//
// Each input is parsed; an error must carry a message. When it parses, the promises of avatar.h
// are checked (node names non-empty and distinct, the chin offset finite, every expression with a
// weight, a target and a finite gain), and parsing the same text again gives the same map. A
// broken promise aborts.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string_view>

#include "avateer/avatar_runtime/avatar.h"
#include "fuzz_target.h"

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  if (input.size() > (std::size_t{1} << 20))
    return avateer::Error(avateer::ErrorKind::kTooLarge, "fuzz", "", "above 1 MiB");  // read_bone_map refuses more
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  const avateer::Result<avateer::avatar::BoneMap> r = avateer::avatar::parse_bone_map(text, "fuzz");
  if (!r) {
    require(!r.error().message().empty());
    require(r.error().source() == "fuzz");
    return r.error();
  }
  const avateer::avatar::BoneMap& m = r.value();
  std::set<std::string> names;
  for (const auto& n : m.nodes) {
    if (!n) continue;
    require(!n->empty());
    require(names.insert(*n).second);
  }
  require(!m.chin_offset || m.chin_offset->allFinite());
  for (const auto& e : m.expressions) {
    require(!e.weight.empty() && !e.target.empty());
    require(std::isfinite(e.gain));
  }
  const auto again = avateer::avatar::parse_bone_map(text, "fuzz-again");
  require(again.ok() && again.value() == m);
  return avateer::Ok{};
}
