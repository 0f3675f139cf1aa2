#include "avateer/data_schema/model_container.h"

#include <zlib.h>

#include <bit>
#include <cstring>
#include <set>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/names.h"

namespace avateer::schema {
namespace {

static_assert(std::endian::native == std::endian::little, "the container code assumes a little-endian host");

constexpr std::uint8_t kMagic[8] = {0x89, 'A', 'V', 'T', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::size_t kMaxNameLength = 64;

void put(std::vector<std::uint8_t>& out, const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  out.insert(out.end(), b, b + n);
}
template <class T>
void put_le(std::vector<std::uint8_t>& out, T v) {
  put(out, &v, sizeof v);
}

// A container name: u16 length (1..64) + bytes, the id rule.
Result<std::string> read_name(ByteReader& r, const std::string& source, const std::string& field) {
  auto len = r.u16(field + " length");
  if (!len) return Error(ErrorKind::kParse, source, field, "truncated: " + len.error().what());
  if (*len == 0 || *len > kMaxNameLength) {
    return Error(ErrorKind::kInvalid, source, field, "length " + std::to_string(*len) + ", expected 1.." + std::to_string(kMaxNameLength));
  }
  auto b = r.bytes(*len, field);
  if (!b) return Error(ErrorKind::kParse, source, field, "truncated: " + b.error().what());
  std::string name(reinterpret_cast<const char*>(b->data()), b->size());
  if (!is_valid_id(name)) return Error(ErrorKind::kInvalid, source, field, "not a valid name (1-64 of [A-Za-z0-9_.-])");
  return name;
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes) { return crc32_update(static_cast<std::uint32_t>(::crc32(0L, Z_NULL, 0)), bytes); }

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  uLong c = crc;
  // zlib takes uInt lengths; feed large spans in pieces.
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - done, 1u << 30);
    c = ::crc32(c, bytes.data() + done, static_cast<uInt>(n));
    done += n;
  }
  return static_cast<std::uint32_t>(c);
}

const Block* Container::find(std::string_view name) const {
  for (const Block& b : blocks) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

Result<std::vector<std::uint8_t>> encode_container(const Container& c, const ContainerLimits& limits) {
  if (!is_valid_id(c.format)) return Error(ErrorKind::kInvalid, "", "format", "\"" + c.format + "\" is not a valid id");
  if (c.blocks.size() > limits.max_blocks) {
    return Error(ErrorKind::kTooLarge, "", "block_count",
                 std::to_string(c.blocks.size()) + " blocks, the limit is " + std::to_string(limits.max_blocks));
  }
  std::set<std::string> names;
  std::vector<std::uint8_t> out;
  put(out, kMagic, sizeof kMagic);
  put_le<std::uint32_t>(out, kContainerVersion);
  put_le<std::uint32_t>(out, static_cast<std::uint32_t>(c.blocks.size()));
  put_le<std::uint16_t>(out, static_cast<std::uint16_t>(c.format.size()));
  put(out, c.format.data(), c.format.size());
  put_le<std::uint32_t>(out, c.format_version);
  put_le<std::uint32_t>(out, crc32(out));
  for (std::size_t i = 0; i < c.blocks.size(); ++i) {
    const Block& b = c.blocks[i];
    const std::string f = "blocks[" + std::to_string(i) + "]";
    if (!is_valid_id(b.name)) return Error(ErrorKind::kInvalid, "", f + ".name", "\"" + b.name + "\" is not a valid id");
    if (!names.insert(b.name).second) return Error(ErrorKind::kInvalid, "", f + ".name", "\"" + b.name + "\" appears twice");
    if (b.bytes.size() > limits.max_block_bytes) return Error(ErrorKind::kTooLarge, "", f + ".size", "block exceeds the block size limit");
    const std::size_t block_start = out.size();
    put_le<std::uint16_t>(out, static_cast<std::uint16_t>(b.name.size()));
    put(out, b.name.data(), b.name.size());
    put_le<std::uint64_t>(out, b.bytes.size());
    const std::uint32_t crc = crc32_update(crc32(std::span(out).subspan(block_start)), b.bytes);
    put_le<std::uint32_t>(out, crc);
    put(out, b.bytes.data(), b.bytes.size());
    if (out.size() > limits.max_total_bytes) return Error(ErrorKind::kTooLarge, "", f, "the container exceeds the total size limit");
  }
  return out;
}

Result<Container> decode_container(std::span<const std::uint8_t> bytes, const std::string& source, const ContainerLimits& limits) {
  if (bytes.size() > limits.max_total_bytes) {
    return Error(ErrorKind::kTooLarge, source, "", std::to_string(bytes.size()) + " bytes, the limit is " + std::to_string(limits.max_total_bytes));
  }
  ByteReader r(bytes, source);
  auto truncated = [&](const Error& e) { return Error(ErrorKind::kParse, source, e.field(), "truncated: " + e.what()); };
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    return Error(ErrorKind::kParse, source, "magic", "not an avateer model container (the first 8 bytes differ)");
  }
  (void)r.bytes(sizeof kMagic, "magic");
  auto version = r.u32("container_version");
  if (!version) return truncated(version.error());
  if (*version != kContainerVersion) {
    return Error(ErrorKind::kVersion, source, "container_version",
                 "this build reads version " + std::to_string(kContainerVersion) + ", found " + std::to_string(*version));
  }
  auto count = r.u32("block_count");
  if (!count) return truncated(count.error());
  if (*count > limits.max_blocks)
    return Error(ErrorKind::kTooLarge, source, "block_count", std::to_string(*count) + " blocks, the limit is " + std::to_string(limits.max_blocks));
  Container c;
  auto format = read_name(r, source, "format");
  if (!format) return format.error();
  c.format = *format;
  auto format_version = r.u32("format_version");
  if (!format_version) return truncated(format_version.error());
  c.format_version = *format_version;
  const std::size_t header_end = bytes.size() - r.remaining();
  auto header_crc = r.u32("header_crc32");
  if (!header_crc) return truncated(header_crc.error());
  if (*header_crc != crc32(bytes.subspan(0, header_end))) return Error(ErrorKind::kChecksum, source, "header_crc32", "header checksum mismatch");

  std::set<std::string> names;
  for (std::uint32_t i = 0; i < *count; ++i) {
    const std::string f = "blocks[" + std::to_string(i) + "]";
    const std::size_t block_start = bytes.size() - r.remaining();
    auto name = read_name(r, source, f + ".name");
    if (!name) return name.error();
    if (!names.insert(*name).second) return Error(ErrorKind::kInvalid, source, f + ".name", "block \"" + *name + "\" appears twice");
    const std::string fb = "block \"" + *name + "\"";
    auto size = r.u64(fb + ".size");
    if (!size) return truncated(size.error());
    const std::size_t block_header_end = bytes.size() - r.remaining();
    auto crc = r.u32(fb + ".crc32");
    if (!crc) return truncated(crc.error());
    if (*size > limits.max_block_bytes)
      return Error(ErrorKind::kTooLarge, source, fb + ".size",
                   std::to_string(*size) + " bytes, the block limit is " + std::to_string(limits.max_block_bytes));
    if (*size > r.remaining()) {
      return Error(ErrorKind::kParse, source, fb,
                   "truncated: the block says " + std::to_string(*size) + " bytes, " + std::to_string(r.remaining()) + " remain");
    }
    const auto payload = r.bytes(static_cast<std::size_t>(*size), fb);
    if (!payload) return truncated(payload.error());
    if (crc32_update(crc32(bytes.subspan(block_start, block_header_end - block_start)), *payload) != *crc)
      return Error(ErrorKind::kChecksum, source, fb, "payload checksum mismatch (the file is damaged)");
    c.blocks.push_back({*name, std::vector<std::uint8_t>(payload->begin(), payload->end())});
  }
  if (r.remaining() != 0) return Error(ErrorKind::kParse, source, "end", std::to_string(r.remaining()) + " unexpected bytes after the last block");
  return c;
}

Status write_container(const std::filesystem::path& path, const Container& c, const ContainerLimits& limits) {
  auto bytes = encode_container(c, limits);
  if (!bytes) return bytes.error().with_source(path.string());
  return write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()));
}

Result<Container> read_container(const std::filesystem::path& path, const ContainerLimits& limits) {
  auto text = read_file(path, limits.max_total_bytes);
  if (!text) return text.error();
  return decode_container(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text->data()), text->size()), path.string(), limits);
}

// ---- ByteWriter ---------------------------------------------------------------------------------

void ByteWriter::u16(std::uint16_t v) { put_le(bytes_, v); }
void ByteWriter::u32(std::uint32_t v) { put_le(bytes_, v); }
void ByteWriter::u64(std::uint64_t v) { put_le(bytes_, v); }
void ByteWriter::f32(float v) { put_le(bytes_, std::bit_cast<std::uint32_t>(v)); }
void ByteWriter::f64(double v) { put_le(bytes_, std::bit_cast<std::uint64_t>(v)); }
void ByteWriter::string(std::string_view s) {
  u32(static_cast<std::uint32_t>(s.size()));
  put(bytes_, s.data(), s.size());
}
void ByteWriter::f64_array(std::span<const double> v) {
  u64(v.size());
  put(bytes_, v.data(), v.size_bytes());
}
void ByteWriter::i32_array(std::span<const std::int32_t> v) {
  u64(v.size());
  put(bytes_, v.data(), v.size_bytes());
}

// ---- ByteReader ---------------------------------------------------------------------------------

Result<std::span<const std::uint8_t>> ByteReader::bytes(std::size_t n, std::string_view field) {
  if (n > remaining()) {
    return Error(ErrorKind::kParse, source_, std::string(field), "needs " + std::to_string(n) + " bytes, " + std::to_string(remaining()) + " remain");
  }
  auto s = bytes_.subspan(pos_, n);
  pos_ += n;
  return s;
}

template <class T>
static Result<T> read_le(Result<std::span<const std::uint8_t>> s) {
  if (!s) return s.error();
  T v;
  std::memcpy(&v, s->data(), sizeof v);
  return v;
}

Result<std::uint8_t> ByteReader::u8(std::string_view field) { return read_le<std::uint8_t>(bytes(1, field)); }
Result<std::uint16_t> ByteReader::u16(std::string_view field) { return read_le<std::uint16_t>(bytes(2, field)); }
Result<std::uint32_t> ByteReader::u32(std::string_view field) { return read_le<std::uint32_t>(bytes(4, field)); }
Result<std::uint64_t> ByteReader::u64(std::string_view field) { return read_le<std::uint64_t>(bytes(8, field)); }
Result<std::int64_t> ByteReader::i64(std::string_view field) { return read_le<std::int64_t>(bytes(8, field)); }
Result<float> ByteReader::f32(std::string_view field) { return read_le<float>(bytes(4, field)); }
Result<double> ByteReader::f64(std::string_view field) { return read_le<double>(bytes(8, field)); }

Result<std::string> ByteReader::string(std::string_view field, std::size_t max_len) {
  auto len = u32(field);
  if (!len) return len.error();
  const std::uint32_t n = *len;
  if (n > max_len)
    return Error(ErrorKind::kTooLarge, source_, std::string(field), "length " + std::to_string(n) + ", the limit is " + std::to_string(max_len));
  auto s = bytes(n, field);
  if (!s) return s.error();
  return std::string(reinterpret_cast<const char*>(s->data()), s->size());
}

Result<std::vector<double>> ByteReader::f64_array(std::string_view field, std::uint64_t max_count) {
  auto n = u64(field);
  if (!n) return n.error();
  if (*n > max_count)
    return Error(ErrorKind::kTooLarge, source_, std::string(field), "count " + std::to_string(*n) + ", the limit is " + std::to_string(max_count));
  if (*n > remaining() / sizeof(double))
    return Error(ErrorKind::kParse, source_, std::string(field), "truncated: count " + std::to_string(*n) + " exceeds the bytes left");
  auto s = bytes(static_cast<std::size_t>(*n) * sizeof(double), field);
  std::vector<double> v(static_cast<std::size_t>(*n));
  std::memcpy(v.data(), s->data(), s->size());
  return v;
}

Result<std::vector<std::int32_t>> ByteReader::i32_array(std::string_view field, std::uint64_t max_count) {
  auto n = u64(field);
  if (!n) return n.error();
  if (*n > max_count)
    return Error(ErrorKind::kTooLarge, source_, std::string(field), "count " + std::to_string(*n) + ", the limit is " + std::to_string(max_count));
  if (*n > remaining() / sizeof(std::int32_t))
    return Error(ErrorKind::kParse, source_, std::string(field), "truncated: count " + std::to_string(*n) + " exceeds the bytes left");
  auto s = bytes(static_cast<std::size_t>(*n) * sizeof(std::int32_t), field);
  std::vector<std::int32_t> v(static_cast<std::size_t>(*n));
  std::memcpy(v.data(), s->data(), s->size());
  return v;
}

Status ByteReader::finish(std::string_view what) const {
  if (remaining() != 0) return Error(ErrorKind::kInvalid, source_, std::string(what), std::to_string(remaining()) + " unexpected bytes at the end");
  return Ok{};
}

}  // namespace avateer::schema
