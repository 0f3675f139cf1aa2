// avateer/data_schema/model_container.h — the versioned binary container for model files.
//
// A model file (the ASM model, later others) is a list of named blocks in one container:
//
//   offset  size  field
//   0       8     magic            89 'A' 'V' 'T' 0D 0A 1A 0A   (PNG-style: catches text-mode damage)
//   8       4     container_version  u32, = 1
//   12      4     block_count        u32, <= limits.max_blocks
//   16      2     format_length      u16, 1..64
//   18      n     format             e.g. "avateer.asm" (names.h id rule)
//   18+n    4     format_version     u32, the version of the blocks' own layout (set by the format)
//   22+n    4     header_crc32       CRC-32 (zlib) of bytes 0 .. 22+n
//   then block_count times:
//           2     name_length  u16, 1..64      name  (names.h id rule, unique in the file)
//           8     size         u64, <= limits.max_block_bytes and <= the bytes left
//           4     crc32        CRC-32 of name_length, name, size and payload (the block's every
//                              byte but the checksum itself)
//           size  payload
//   and nothing after the last block.
// All integers little-endian. Full layout and rules: data-schema/docs/model-container.md. What the
// blocks of a given format hold is that format's business (the trainer defines the ASM blocks);
// ByteWriter / ByteReader below give them bounds-checked little-endian primitives.
//
//   Container c{"avateer.asm", 1, {}};
//   ByteWriter w; w.u32(68); w.f64_array(mean); c.blocks.push_back({"mean_shape", w.take()});
//   Status s = write_container("face.avtm", c);
//   Result<Container> back = read_container("face.avtm");
//   ByteReader r(back->find("mean_shape")->bytes, "face.avtm: mean_shape");
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::uint32_t kContainerVersion = 1;

struct ContainerLimits {
  std::uint64_t max_total_bytes = std::uint64_t{1} << 30;  // 1 GiB
  std::uint64_t max_block_bytes = std::uint64_t{1} << 30;
  std::uint32_t max_blocks = 1024;
};

struct Block {
  std::string name;
  std::vector<std::uint8_t> bytes;
  bool operator==(const Block&) const = default;
};

struct Container {
  std::string format;                // what the blocks are, e.g. "avateer.asm"
  std::uint32_t format_version = 1;  // the version of that format's block layout
  std::vector<Block> blocks;
  bool operator==(const Container&) const = default;

  const Block* find(std::string_view name) const;
};

// Serialises a container. Fails (kInvalid) on a bad format or block name, a duplicate block name,
// or more than max_blocks blocks.
Result<std::vector<std::uint8_t>> encode_container(const Container& c, const ContainerLimits& limits = {});
// Parses and checks a container: magic, version, every length against the limits and the bytes
// left, both checksums, names, and no trailing bytes. `source` names the input in errors.
Result<Container> decode_container(std::span<const std::uint8_t> bytes, const std::string& source, const ContainerLimits& limits = {});

Status write_container(const std::filesystem::path& path, const Container& c, const ContainerLimits& limits = {});
Result<Container> read_container(const std::filesystem::path& path, const ContainerLimits& limits = {});

// CRC-32 (zlib's, as in PNG and gzip). crc32(b) == crc32_update(crc32({}), b); chains.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);
std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes);

// Little-endian writer for block payloads.
class ByteWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v);
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v);
  void f64(double v);
  void string(std::string_view s);                                                                // u32 length + bytes
  void f64_array(std::span<const double> v);                                                      // u64 count + values
  void i32_array(std::span<const std::int32_t> v);                                                // u64 count + values
  void raw(std::span<const std::uint8_t> b) { bytes_.insert(bytes_.end(), b.begin(), b.end()); }  // as they are
  void raw(std::string_view s) { bytes_.insert(bytes_.end(), s.begin(), s.end()); }
  std::size_t size() const { return bytes_.size(); }
  void reserve(std::size_t n) { bytes_.reserve(n); }
  void clear() { bytes_.clear(); }  // keeps the capacity, for a writer reused per record
  std::vector<std::uint8_t> take() { return std::move(bytes_); }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Little-endian, bounds-checked reader for block payloads. Every read fails with an Error naming
// `source` and the field when the bytes run out or a count exceeds `max_count`.
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}

  Result<std::uint8_t> u8(std::string_view field);
  Result<std::uint16_t> u16(std::string_view field);
  Result<std::uint32_t> u32(std::string_view field);
  Result<std::uint64_t> u64(std::string_view field);
  Result<std::int64_t> i64(std::string_view field);
  Result<float> f32(std::string_view field);
  Result<double> f64(std::string_view field);                                      // any bit pattern; check finiteness yourself
  Result<std::string> string(std::string_view field, std::size_t max_len = 4096);  // u32 length + bytes
  // The next n bytes, as a view into the input.
  Result<std::span<const std::uint8_t>> bytes(std::size_t n, std::string_view field);
  Result<std::vector<double>> f64_array(std::string_view field, std::uint64_t max_count);
  Result<std::vector<std::int32_t>> i32_array(std::string_view field, std::uint64_t max_count);

  std::size_t remaining() const { return bytes_.size() - pos_; }
  // Fails unless every byte was read.
  Status finish(std::string_view what) const;

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::string source_;
};

}  // namespace avateer::schema
