// libFuzzer target "gltf": the reader on untrusted bytes (GLB or glTF JSON, from memory), then the
// writer on whatever it accepted. A Document the reader accepts must encode, and read back equal;
// anything else is a bug, reported by abort().
#include <cstdint>
#include <cstdlib>
#include <span>

#include "avateer/gltf_io/io.h"
#include "fuzz_target.h"

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  avateer::gltf::ReadOptions options;
  options.max_input_bytes = std::size_t{1} << 20;
  options.max_decoded_values = std::size_t{1} << 20;  // keeps each run small and fast
  auto doc = avateer::gltf::parse_gltf(input, "fuzz", options);
  if (!doc) return doc.error();
  auto bytes = avateer::gltf::encode_glb(*doc);
  if (!bytes) std::abort();  // validate() accepted it when reading, so the writer must too
  // Default limits here: strips and fans read as lists decode to more indices than the input had.
  auto back = avateer::gltf::parse_gltf(*bytes, "fuzz-again");
  if (!back || !(*back == *doc)) std::abort();
  return avateer::Ok{};
}
