// Private helpers shared by the wire message codecs.
#pragma once

#include <flatbuffers/flatbuffers.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "avateer/data_schema/names.h"
#include "avateer/data_schema/wire.h"

namespace avateer::schema::detail {

inline Error wire_invalid(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, source, field, what);
}

// FlatBuffers reads scalars in place, so the buffer's address must be aligned for the widest of
// them (8 bytes); its verifier only checks alignment relative to the buffer's start. Transports
// may hand over payloads at any address (libnats puts a payload right after its subject), so a
// misaligned input is copied into `storage` first.
inline std::span<const std::uint8_t> aligned(std::span<const std::uint8_t> bytes, std::vector<std::uint64_t>& storage) {
  if (reinterpret_cast<std::uintptr_t>(bytes.data()) % alignof(std::uint64_t) == 0) return bytes;
  if (bytes.size() > kMaxMessageBytes) return bytes;  // refused by size before anything reads it
  storage.assign((bytes.size() + 7) / 8, 0);
  std::memcpy(storage.data(), bytes.data(), bytes.size());
  return {reinterpret_cast<const std::uint8_t*>(storage.data()), bytes.size()};
}

// Size limit, identifier and the FlatBuffers verifier, in that order. `bytes` must be 8-aligned
// (see aligned()).
template <class Table>
Result<const Table*> verify_message(std::span<const std::uint8_t> bytes, const std::string& source, const char* identifier, const char* type_name) {
  if (bytes.size() > kMaxMessageBytes) {
    return Error(ErrorKind::kTooLarge, source, "", std::to_string(bytes.size()) + " bytes, the limit is " + std::to_string(kMaxMessageBytes));
  }
  if (bytes.size() < 8)
    return Error(ErrorKind::kParse, source, "", std::string("too short for a ") + type_name + " (" + std::to_string(bytes.size()) + " bytes)");
  if (!flatbuffers::BufferHasIdentifier(bytes.data(), identifier)) {
    return Error(ErrorKind::kParse, source, "file_identifier", std::string("not a ") + type_name + " (expected identifier " + identifier + ")");
  }
  flatbuffers::Verifier::Options opts;
  opts.max_depth = 16;
  opts.max_tables = 100000;
  flatbuffers::Verifier v(bytes.data(), bytes.size(), opts);
  if (!v.VerifyBuffer<Table>(identifier)) {
    return Error(ErrorKind::kParse, source, "", std::string("the FlatBuffers verifier rejects this ") + type_name + " (malformed or truncated)");
  }
  return flatbuffers::GetRoot<Table>(bytes.data());
}

inline Status check_version(std::uint16_t v, const std::string& source) {
  if (v != kWireVersion) {
    return Error(ErrorKind::kVersion, source, "schema_version",
                 "this build reads version " + std::to_string(kWireVersion) + ", found " + std::to_string(v));
  }
  return Ok{};
}

inline Status check_user(const flatbuffers::String* s, const std::string& source, const char* field = "user") {
  if (!s) return wire_invalid(source, field, "missing");
  if (!is_valid_channel_name(s->string_view())) return wire_invalid(source, field, "expected 1-64 of [A-Za-z0-9_-]");
  return Ok{};
}

inline Status check_user(const std::string& s, const char* field = "user") {
  if (!is_valid_channel_name(s)) return wire_invalid("", field, "\"" + s + "\" is not 1-64 of [A-Za-z0-9_-]");
  return Ok{};
}

inline bool finite(float v) { return std::isfinite(v); }

inline std::vector<std::uint8_t> release(flatbuffers::FlatBufferBuilder& fbb) {
  return std::vector<std::uint8_t>(fbb.GetBufferPointer(), fbb.GetBufferPointer() + fbb.GetSize());
}

}  // namespace avateer::schema::detail
