#include "container.h"

#include <algorithm>
#include <cstring>

namespace avateer::gltf::detail {
namespace {

constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON", little-endian
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

std::uint32_t u32_at(std::span<const std::uint8_t> bytes, std::size_t offset) {
  std::uint32_t v;
  std::memcpy(&v, bytes.data() + offset, 4);
  return v;  // little-endian host (static_assert in accessors.cpp)
}

Error parse_error(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kParse, source, field, what);
}

}  // namespace

bool looks_like_glb(std::span<const std::uint8_t> bytes) { return bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0; }

Result<GlbLayout> check_glb(std::span<const std::uint8_t> bytes, const std::string& source) {
  if (bytes.size() < 12) {
    return parse_error(source, "header", "truncated: " + std::to_string(bytes.size()) + " bytes, a GLB header has 12");
  }
  if (!looks_like_glb(bytes)) return parse_error(source, "header.magic", "expected \"glTF\"");
  const std::uint32_t version = u32_at(bytes, 4);
  if (version != 2) {
    return Error(ErrorKind::kVersion, source, "header.version", "this reader knows GLB version 2, found " + std::to_string(version));
  }
  GlbLayout g;
  g.length = u32_at(bytes, 8);
  if (g.length > bytes.size()) {
    return parse_error(source, "header.length",
                       "says " + std::to_string(g.length) + " bytes, the input has " + std::to_string(bytes.size()) + " (truncated?)");
  }
  if (g.length < 20) {
    return parse_error(source, "header.length", "is " + std::to_string(g.length) + ", too small for a JSON chunk (20 bytes)");
  }
  const std::uint64_t json_length = u32_at(bytes, 12);
  if (u32_at(bytes, 16) != kChunkJson) return parse_error(source, "chunks[0].type", "expected JSON");
  if (json_length == 0 || 20 + json_length > g.length) {
    return parse_error(source, "chunks[0].length",
                       std::to_string(json_length) + " bytes of JSON do not fit in the " + std::to_string(g.length) + "-byte GLB");
  }
  g.json = std::string_view(reinterpret_cast<const char*>(bytes.data()) + 20, static_cast<std::size_t>(json_length));
  const std::uint64_t bin_header = 20 + json_length;
  if (bin_header < g.length) {
    if (bin_header + 8 > g.length) {
      return parse_error(source, "chunks[1]", "truncated chunk header after the JSON chunk");
    }
    const std::uint64_t bin_length = u32_at(bytes, static_cast<std::size_t>(bin_header));
    if (u32_at(bytes, static_cast<std::size_t>(bin_header + 4)) != kChunkBin) {
      return parse_error(source, "chunks[1].type", "expected BIN (the only second chunk glTF defines)");
    }
    if (bin_length == 0 || bin_length % 4 != 0) {
      return parse_error(source, "chunks[1].length", "is " + std::to_string(bin_length) + ", expected a positive multiple of 4");
    }
    if (bin_header + 8 + bin_length > g.length) {
      return parse_error(source, "chunks[1].length",
                         std::to_string(bin_length) + " bytes of BIN do not fit in the " + std::to_string(g.length) + "-byte GLB (truncated?)");
    }
    g.bin_size = static_cast<std::size_t>(bin_length);
  }
  return g;
}

Status check_json_depth(std::string_view json, int max_depth, const std::string& source) {
  int depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (char c : json) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > max_depth) {
        return Error(ErrorKind::kTooLarge, source, "json", "nests deeper than ReadOptions::max_json_depth (" + std::to_string(max_depth) + ")");
      }
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return Ok{};
}

Status looks_like_json(std::string_view text, const std::string& source) {
  std::size_t i = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) ++i;
  if (i < text.size() && text[i] == '{') return Ok{};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string found;
  for (std::size_t k = 0; k < std::min<std::size_t>(text.size(), 4); ++k) {
    const auto b = static_cast<unsigned char>(text[k]);
    found += std::string(k ? " " : "") + kHex[b >> 4] + kHex[b & 15];
  }
  return parse_error(source, "header.magic",
                     "expected the GLB magic \"glTF\" or a JSON object, found " + (found.empty() ? std::string("no bytes") : found));
}

bool geometry_neutral_extension(std::string_view name) {
  static constexpr std::string_view kKnown[] = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_texture_basisu",
                                                "EXT_texture_webp",      "KHR_lights_punctual",   "KHR_materials_"};
  for (std::string_view k : kKnown) {
    if (name.substr(0, k.size()) == k) return true;
  }
  return false;
}

}  // namespace avateer::gltf::detail
