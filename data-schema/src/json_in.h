// Private: reading nlohmann::json with the field path kept, for error messages that name the
// field ("faces[0].landmarks[12][1]"). Helpers throw FieldError, which each public reader catches
// at its edge and returns as an Error. No exception leaves the module.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "avateer/data_schema/result.h"

namespace avateer::schema::detail {

struct FieldError {
  ErrorKind kind;
  std::string field;
  std::string what;
};

inline std::string json_type_name(const nlohmann::json& j) {
  if (j.is_number_integer()) return "an integer";
  if (j.is_number()) return "a number";
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::object: return "an object";
    default: return "a value";
  }
}

class JsonIn {
 public:
  JsonIn(const nlohmann::json& j, std::string path) : j_(&j), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  const nlohmann::json& raw() const { return *j_; }

  [[noreturn]] void fail(const std::string& what, ErrorKind kind = ErrorKind::kInvalid) const {
    throw FieldError{kind, path_.empty() ? "(top level)" : path_, what};
  }

  // Requires an object whose keys are all in `allowed`.
  const JsonIn& object(std::initializer_list<std::string_view> allowed) const {
    if (!j_->is_object()) fail("expected an object, found " + json_type_name(*j_));
    for (const auto& [key, value] : j_->items()) {
      bool ok = false;
      for (std::string_view a : allowed) ok = ok || key == a;
      if (!ok) JsonIn(value, child_path(key)).fail("unknown field (this version allows: " + list(allowed) + ")");
    }
    return *this;
  }
  // Requires an object, any keys.
  const JsonIn& any_object() const {
    if (!j_->is_object()) fail("expected an object, found " + json_type_name(*j_));
    return *this;
  }

  bool has(std::string_view key) const { return j_->is_object() && j_->contains(key) && !(*j_)[std::string(key)].is_null(); }

  JsonIn operator[](std::string_view key) const {
    if (!j_->is_object()) fail("expected an object, found " + json_type_name(*j_));
    const auto it = j_->find(key);
    if (it == j_->end()) JsonIn(*j_, child_path(key)).fail("missing required field");
    return JsonIn(*it, child_path(key));
  }
  std::optional<JsonIn> optional(std::string_view key) const {
    if (!has(key)) return std::nullopt;
    return (*this)[key];
  }

  // Arrays.
  std::size_t array(std::size_t min_size, std::size_t max_size) const {
    if (!j_->is_array()) fail("expected an array, found " + json_type_name(*j_));
    const std::size_t n = j_->size();
    if (n < min_size || n > max_size) {
      fail("expected " + (min_size == max_size ? std::to_string(min_size) : std::to_string(min_size) + " to " + std::to_string(max_size)) +
               " entries, found " + std::to_string(n),
           n > max_size ? ErrorKind::kTooLarge : ErrorKind::kInvalid);
    }
    return n;
  }
  JsonIn at(std::size_t i) const { return JsonIn((*j_)[i], path_ + "[" + std::to_string(i) + "]"); }

  // Scalars.
  double number(double lo = -std::numeric_limits<double>::max(), double hi = std::numeric_limits<double>::max()) const {
    if (!j_->is_number()) fail("expected a number, found " + json_type_name(*j_));
    const double v = j_->get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    if (v < lo || v > hi) fail("expected a number in [" + num(lo) + ", " + num(hi) + "], found " + num(v));
    return v;
  }
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const {
    if (!j_->is_number_integer()) fail("expected an integer, found " + json_type_name(*j_));
    if (j_->is_number_unsigned() && j_->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      fail("integer out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    const std::int64_t v = j_->get<std::int64_t>();
    if (v < lo || v > hi) fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " + std::to_string(v));
    return v;
  }
  bool boolean() const {
    if (!j_->is_boolean()) fail("expected true or false, found " + json_type_name(*j_));
    return j_->get<bool>();
  }
  std::string string(std::size_t max_len = 4096, bool allow_empty = false) const {
    if (!j_->is_string()) fail("expected a string, found " + json_type_name(*j_));
    std::string s = j_->get<std::string>();
    if (s.empty() && !allow_empty) fail("expected a non-empty string");
    if (s.size() > max_len) fail("string of " + std::to_string(s.size()) + " bytes, the limit is " + std::to_string(max_len));
    return s;
  }
  // One of `choices`; returns its index.
  std::size_t choice(std::initializer_list<std::string_view> choices) const {
    const std::string s = string(256);
    std::size_t i = 0;
    for (std::string_view c : choices) {
      if (s == c) return i;
      ++i;
    }
    fail("expected one of " + list(choices) + ", found \"" + s + "\"");
  }

  // The "format" / "version" header every avateer JSON file starts with.
  void expect_format(std::string_view format, std::int64_t version) const {
    any_object();
    const std::string f = (*this)["format"].string(256);
    if (f != format) (*this)["format"].fail("expected \"" + std::string(format) + "\", found \"" + f + "\"", ErrorKind::kVersion);
    const JsonIn v = (*this)["version"];
    if (!v.raw().is_number_integer()) v.fail("expected an integer, found " + json_type_name(v.raw()));
    if (v.raw().get<std::int64_t>() != version) {
      v.fail("this build reads version " + std::to_string(version) + ", found " + v.raw().dump(), ErrorKind::kVersion);
    }
  }

 private:
  std::string child_path(std::string_view key) const { return path_.empty() ? std::string(key) : path_ + "." + std::string(key); }
  static std::string list(std::initializer_list<std::string_view> items) {
    std::string out;
    for (std::string_view s : items) out += (out.empty() ? "" : ", ") + std::string(s);
    return out;
  }
  static std::string num(double v) { return nlohmann::json(v).dump(); }

  const nlohmann::json* j_;
  std::string path_;
};

// Parses JSON text and runs `read(JsonIn)` on it, turning parse errors and FieldErrors into an
// Error naming `source`.
template <class T, class F>
Result<T> read_json(std::string_view text, const std::string& source, F&& read) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    return Error(ErrorKind::kParse, source, "byte " + std::to_string(e.byte), std::string("not valid JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {
    return Error(ErrorKind::kParse, source, "", std::string("not valid JSON: ") + e.what());
  }
  try {
    return read(JsonIn(j, ""));
  } catch (const FieldError& e) {
    return Error(e.kind, source, e.field, e.what);
  } catch (const nlohmann::json::exception& e) {
    return Error(ErrorKind::kInvalid, source, "", e.what());
  }
}

// Finite check for writers (JSON has no NaN).
inline void require_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw FieldError{ErrorKind::kInvalid, field, "value is not finite (JSON cannot hold NaN or infinity)"};
}

}  // namespace avateer::schema::detail
