// A minimal streaming JSON writer for the GLB writer: objects, arrays, strings, numbers. Numbers
// are written so that they read back exactly: integers as integers, floats as the shortest
// decimal of their (exact) double value. Strings must be valid UTF-8 (validate() checks names).
// Internal to gltf-io.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace avateer::gltf::detail {

class JsonWriter {
 public:
  void begin_object() { open('{'); }
  void end_object() { close('}'); }
  void begin_array() { open('['); }
  void end_array() { close(']'); }

  // The key of the next member of the current object.
  void key(std::string_view k) {
    separate();
    string(k);
    out_ += ':';
    after_key_ = true;
  }

  void value(std::string_view s) { separate(), string(s); }
  void value(const char* s) { value(std::string_view(s)); }
  void value(float v) { number(static_cast<double>(v)); }
  void value(std::size_t v) {
    separate();
    char buf[32];
    out_.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  }
  void value(int v) {
    separate();
    char buf[32];
    out_.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  }

  template <class T>
  void member(std::string_view k, const T& v) {
    key(k);
    value(v);
  }
  template <class... A>
  void member_array(std::string_view k, const A&... a) {
    key(k);
    array(a...);
  }

  template <class T>
  void array(const std::vector<T>& values) {
    begin_array();
    for (const T& v : values) value(v);
    end_array();
  }
  void array(const float* values, std::size_t n) {
    begin_array();
    for (std::size_t i = 0; i < n; ++i) value(values[i]);
    end_array();
  }

  // A value already encoded as JSON text (written verbatim; the caller vouches for it).
  void raw(std::string_view json) {
    separate();
    out_ += json;
  }

  const std::string& text() const { return out_; }

 private:
  void open(char c) {
    separate();
    out_ += c;
    first_.push_back(true);
  }
  void close(char c) {
    out_ += c;
    first_.pop_back();
  }
  // A comma before every element but the first of its container; none right after a key.
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (first_.empty()) return;
    if (!first_.back()) out_ += ',';
    first_.back() = false;
  }
  void number(double v) {
    separate();
    char buf[64];
    out_.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  }
  void string(std::string_view s) {
    static constexpr char kHex[] = "0123456789abcdef";
    out_ += '"';
    for (char c : s) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        out_ += '\\';
        out_ += c;
      } else if (u < 0x20) {
        out_ += "\\u00";
        out_ += kHex[u >> 4];
        out_ += kHex[u & 15];
      } else {
        out_ += c;
      }
    }
    out_ += '"';
  }

  std::string out_;
  std::vector<bool> first_;
  bool after_key_ = false;
};

}  // namespace avateer::gltf::detail
