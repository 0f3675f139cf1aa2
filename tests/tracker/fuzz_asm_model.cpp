// libFuzzer target "asm_model": the ASM model reader (asm_core/model_io.h) on untrusted bytes, then
// the writer on whatever it accepted. A model the reader accepts must encode, decode again to an
// equal model, and re-encode to the same bytes; anything else is a bug, reported by abort().
//
// Two input forms, so that mutations reach the blocks' parsers past the container's checksums:
// - bytes starting with the container magic (0x89 'A' 'V' 'T'): a model file, decoded as is;
// - anything else: a list of blocks, each u8 name index (mod 10: mean_shape, eigen, profiles,
//   landmarks, box, template, ibug68, training_options, an unknown "extra", or cascade), u32 length (little-endian, cut
//   to the bytes left), payload; a repeated name keeps its first block. The blocks are wrapped in
//   an "avateer.asm" container (version 2 when a cascade block is among them, else version 1)
//   with good checksums and decoded.
// Seeds: fuzz/corpus/asm_model/ (*.avtm, *.blocks), written by model_io_test.cpp's SeedCorpus.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <set>
#include <span>
#include <string>

#include "avateer/asm_core/model_io.h"
#include "avateer/data_schema/model_container.h"
#include "fuzz_target.h"

namespace {

using avateer::asm_core::AsmModel;

avateer::schema::Container as_container(std::span<const std::uint8_t> in) {
  static constexpr const char* kNames[] = {"mean_shape", "eigen",  "profiles",         "landmarks", "box",
                                           "template",   "ibug68", "training_options", "extra",     "cascade"};
  avateer::schema::Container c{std::string(avateer::asm_core::kModelFormat), avateer::asm_core::kProfileModelFormatVersion, {}};
  std::set<std::string> seen;
  std::size_t pos = 0;
  while (in.size() - pos >= 5) {
    const std::string name = kNames[in[pos] % 10];
    std::uint32_t length = 0;
    std::memcpy(&length, in.data() + pos + 1, 4);
    pos += 5;
    const std::size_t n = std::min<std::size_t>(length, in.size() - pos);
    if (name == "cascade") c.format_version = avateer::asm_core::kModelFormatVersion;
    if (seen.insert(name).second)
      c.blocks.push_back(
          {name, std::vector<std::uint8_t>(in.begin() + static_cast<std::ptrdiff_t>(pos), in.begin() + static_cast<std::ptrdiff_t>(pos + n))});
    pos += n;
  }
  return c;
}

}  // namespace

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::span<const std::uint8_t> in = input;
  const std::uint8_t* data = input.data();
  const std::size_t size = input.size();
  static constexpr std::uint8_t kMagic[4] = {0x89, 'A', 'V', 'T'};
  std::vector<std::uint8_t> wrapped;
  std::span<const std::uint8_t> file = in;
  if (size < 4 || std::memcmp(data, kMagic, 4) != 0) {
    auto bytes = avateer::schema::encode_container(as_container(in));
    if (!bytes) std::abort();  // names from the table, unique: always encodable
    wrapped = std::move(*bytes);
    file = wrapped;
  }
  auto model = avateer::asm_core::decode_model(file, "fuzz");
  if (!model) {
    if (model.error().message().empty()) std::abort();
    return model.error();
  }
  auto encoded = avateer::asm_core::encode_model(*model);
  if (!encoded) std::abort();  // the reader accepted it, so the writer must too
  auto back = avateer::asm_core::decode_model(*encoded, "fuzz-again");
  if (!back || !(*back == *model)) std::abort();
  auto again = avateer::asm_core::encode_model(*back);
  if (!again || *again != *encoded) std::abort();  // deterministic
  return avateer::Ok{};
}
