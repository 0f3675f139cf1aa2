// Checks done on the raw bytes before tinygltf sees them: the GLB header and chunk layout (all
// lengths inside the input), and the JSON nesting depth (tinygltf converts extras recursively).
// Internal to gltf-io.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "avateer/data_schema/result.h"

namespace avateer::gltf::detail {

// True when bytes start with the GLB magic "glTF".
bool looks_like_glb(std::span<const std::uint8_t> bytes);

struct GlbLayout {
  std::size_t length = 0;    // the header's total length (<= input size)
  std::string_view json;     // the JSON chunk's content
  std::size_t bin_size = 0;  // the BIN chunk's length, 0 when there is none
};

// Validates a GLB container: 12-byte header with magic "glTF", version 2 (else kVersion), a total
// length no larger than the input; a first chunk of type JSON inside that length; an optional
// second chunk of type BIN whose 8-byte header and data lie inside it, with a length that is a
// multiple of 4. Anything else is kParse, naming the field ("header.length", "chunks[1].length").
Result<GlbLayout> check_glb(std::span<const std::uint8_t> bytes, const std::string& source);

// Fails (kTooLarge, field "json") when arrays/objects nest deeper than max_depth. Brackets inside
// strings do not count. Does not otherwise validate the JSON.
Status check_json_depth(std::string_view json, int max_depth, const std::string& source);

// Fails (kParse, field "header.magic") unless text, after an optional UTF-8 byte order mark and
// white space, starts with '{' (glTF JSON is an object). Used when the input is not GLB.
Status looks_like_json(std::string_view text, const std::string& source);

// True for required extensions that change nothing a Document holds (materials, textures,
// lights, KHR_mesh_quantization whose integer attributes the reader converts). Any other
// required extension (e.g. Draco or meshopt compression) is refused by the reader.
bool geometry_neutral_extension(std::string_view name);

}  // namespace avateer::gltf::detail
