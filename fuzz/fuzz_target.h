// fuzz/fuzz_target.h — what every fuzz target defines (avateer_fuzzer in cmake/avateer.cmake).
//
// A target is one function, avateer::fuzz::run_one(input): it runs the input through the reader
// it fuzzes, checks that reader's promises (whatever it accepts writes and reads back, its
// invariants), calling std::abort() on a broken one, and returns the reader's verdict: Ok when
// the input decodes, the reader's Error when the reader refuses it.
// - Sanitizer build: fuzz/entry.cpp makes it libFuzzer's LLVMFuzzerTestOneInput (the verdict is
//   not used: refusing an input is a reader's job, not a bug).
// - Normal build: fuzz/replay_main.cpp runs every seed of the target's corpus through it once
//   and checks each verdict against fuzz/corpus/invalid.txt: a seed listed there must be refused,
//   every other seed must decode (fuzz/README.md).
#pragma once

#include <cstdint>
#include <span>

#include "avateer/data_schema/result.h"

namespace avateer::fuzz {

Status run_one(std::span<const std::uint8_t> input);

// The verdict of a reader's result.
template <class T>
Status verdict(const Result<T>& r) {
  if (r) return Ok{};
  return r.error();
}

}  // namespace avateer::fuzz
