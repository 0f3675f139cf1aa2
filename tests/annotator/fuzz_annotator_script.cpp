// libFuzzer target "annotator_script": the annotator window's script parser (annotator/app.h,
// check_script) on untrusted bytes. Any input must give a count or an Error naming the source; a
// count must be stable (parsing the same bytes twice gives the same count). Anything else (a crash,
// a hang, an exception) is a bug. Seeds: fuzz/corpus/annotator_script/ (hand-written scripts).
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/annotator/app.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  auto first = avateer::annotator::check_script(text, "fuzz.txt");
  if (first) {
    auto again = avateer::annotator::check_script(text, "fuzz.txt");
    if (!again || *again != *first) std::abort();
  } else if (first.error().message().find("fuzz.txt") == std::string::npos) {
    std::abort();  // every error names its source
  }
  return avateer::fuzz::verdict(first);
}
