// libFuzzer target "crops_csv": trainer/folds.h's parse_crops_csv on untrusted bytes. Any input
// must give rows or an Error naming the source; rows must be stable (the same bytes parse to the
// same rows) and each row's source photo its folder and stem. Anything else (a crash, a hang, an
// exception) is a bug. Seeds: fuzz/corpus/crops_csv/ (faces68-large's header and rows, bad files).
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/trainer/folds.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  auto first = avateer::trainer::parse_crops_csv(text, "fuzz.csv");
  if (first) {
    auto again = avateer::trainer::parse_crops_csv(text, "fuzz.csv");
    if (!again || *again != *first) std::abort();
    for (const auto& r : *first) {
      if (r.folder.empty() || r.stem.empty() || !r.source_photo.starts_with(r.folder + "/")) std::abort();
    }
  } else if (first.error().message().find("fuzz.csv") == std::string::npos) {
    std::abort();  // every error names its source
  }
  return avateer::fuzz::verdict(first);
}
