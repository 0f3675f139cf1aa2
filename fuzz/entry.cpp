// libFuzzer's entry point for a fuzz target (fuzz_target.h), in the sanitizer build.
#include <cstddef>
#include <cstdint>

#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)avateer::fuzz::run_one(std::span<const std::uint8_t>(data, size));
  return 0;
}
