// libFuzzer target "eval_faces": trainer/fold_report.h's parse_run_json on untrusted bytes. Any
// input gives a RunReport or an Error naming the source; an accepted report written again and
// read back gives the same faces. Anything else (a crash, a hang, an exception) is a bug.
// Seeds: fuzz/corpus/eval_faces/.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/trainer/fold_report.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  auto r = avateer::trainer::parse_run_json(text, "fuzz.json");
  if (!r) {
    if (r.error().message().find("fuzz.json") == std::string::npos) std::abort();
    return r.error();
  }
  auto again = avateer::trainer::parse_run_json(avateer::trainer::format_run_json(*r), "again.json");
  if (!again || again->faces.size() != r->faces.size()) std::abort();
  for (std::size_t i = 0; i < r->faces.size(); ++i) {
    const auto& a = r->faces[i];
    const auto& b = again->faces[i];
    if (a.image != b.image || a.fold != b.fold || a.outcome.has_value() != b.outcome.has_value()) std::abort();
    if (a.outcome && a.outcome->nme != b.outcome->nme) std::abort();
  }
  return avateer::Ok{};
}
