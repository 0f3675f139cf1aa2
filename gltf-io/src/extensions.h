// The root `extensions` object as JSON text: tinygltf's values to text, and the normal form that
// validate() requires and the reader produces (document.h, Document::extensions). Internal to
// gltf-io.
#pragma once

#include <map>
#include <string>

namespace tinygltf {
class Value;
}

namespace avateer::gltf::detail {

// Each extension's value as compact JSON text in the normal form (an object; a value tinygltf
// read as empty becomes "{}").
std::map<std::string, std::string> extensions_json(const std::map<std::string, tinygltf::Value>& extensions);

}  // namespace avateer::gltf::detail
