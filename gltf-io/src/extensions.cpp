// Extension values as JSON text. The normal form is what tinygltf's reader keeps of a JSON value,
// written compactly by nlohmann-json: object keys sorted, nulls and empty arrays or objects
// dropped (recursively, as tinygltf drops them), integers cast to 32-bit int as tinygltf casts
// them, floats in the shortest form that reads back exactly. It is idempotent, so text the reader
// produced goes through the writer and the reader again unchanged.
#include "extensions.h"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include "avateer/gltf_io/document.h"

namespace avateer::gltf {
namespace {

using nlohmann::json;

// nullopt-like: a null json means "dropped".
json normal(const json& v) {
  switch (v.type()) {
    case json::value_t::object: {
      json out = json::object();
      for (auto it = v.begin(); it != v.end(); ++it) {
        json m = normal(it.value());
        if (!m.is_null()) out[it.key()] = std::move(m);
      }
      return out.empty() ? json() : out;
    }
    case json::value_t::array: {
      json out = json::array();
      for (const json& e : v) {
        json m = normal(e);
        if (!m.is_null()) out.push_back(std::move(m));
      }
      return out.empty() ? json() : out;
    }
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return json(static_cast<int>(v.get<std::int64_t>()));
    case json::value_t::number_float:
    case json::value_t::string:
    case json::value_t::boolean: return v;
    default: return json();
  }
}

std::string dump(const json& v) { return v.dump(-1, ' ', false, json::error_handler_t::replace); }

json from_tinygltf(const tinygltf::Value& v) {
  switch (v.Type()) {
    case tinygltf::BOOL_TYPE: return json(v.Get<bool>());
    case tinygltf::INT_TYPE: return json(v.Get<int>());
    case tinygltf::REAL_TYPE: return json(v.Get<double>());
    case tinygltf::STRING_TYPE: return json(v.Get<std::string>());
    case tinygltf::ARRAY_TYPE: {
      json out = json::array();
      for (std::size_t i = 0; i < v.ArrayLen(); ++i) out.push_back(from_tinygltf(v.Get(static_cast<int>(i))));
      return out;
    }
    case tinygltf::OBJECT_TYPE: {
      json out = json::object();
      for (const std::string& k : v.Keys()) out[k] = from_tinygltf(v.Get(k));
      return out;
    }
    default: return json();
  }
}

}  // namespace

namespace detail {

std::map<std::string, std::string> extensions_json(const std::map<std::string, tinygltf::Value>& extensions) {
  std::map<std::string, std::string> out;
  for (const auto& [name, value] : extensions) {
    const json n = normal(from_tinygltf(value));
    out[name] = n.is_object() ? dump(n) : std::string("{}");
  }
  return out;
}

}  // namespace detail

Result<std::string> normal_extension_json(std::string_view text) {
  json v = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (v.is_discarded()) return Error(ErrorKind::kParse, "", "", "not JSON text");
  if (!v.is_object()) return Error(ErrorKind::kInvalid, "", "", "expected a JSON object, found " + std::string(v.type_name()));
  const json n = normal(v);
  return n.is_object() ? dump(n) : std::string("{}");
}

}  // namespace avateer::gltf
