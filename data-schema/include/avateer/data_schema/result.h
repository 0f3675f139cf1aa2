// avateer/data_schema/result.h — the error and result types every module returns.
//
// Expected failures (a missing file, a malformed field, a bad checksum, an unknown version, a
// hostile packet) are returned, never thrown and never printed. An `Error` names the thing that
// failed (`source`: a file path, or a label such as "FaceFrame packet"), the `field` inside it
// (a path such as `faces[0].landmarks[12].x`), and says what was expected and what was found.
//
//   Result<Annotation> a = read_annotation("photo.avateer.json");
//   if (!a) { std::cerr << a.error().message() << "\n"; return 1; }
//   use(a.value());
//
// Thread safety: plain values; copies are independent.
#pragma once

#include <string>
#include <utility>
#include <variant>

#include "avateer/data_schema/check.h"

namespace avateer {

// What kind of failure, for callers that react differently (e.g. retry on Io, not on Invalid).
enum class ErrorKind {
  kIo,           // the file could not be opened, read or written
  kParse,        // the bytes are not the syntax expected (not JSON, not XML, truncated)
  kInvalid,      // well-formed but a field is missing, of the wrong type, out of range, NaN, ...
  kVersion,      // a format or version this build does not read
  kChecksum,     // stored and computed checksums differ
  kTooLarge,     // the input exceeds a documented size limit
  kUnsupported,  // a valid input that uses a feature this build does not implement
};

const char* to_string(ErrorKind kind);

class Error {
 public:
  Error(ErrorKind kind, std::string source, std::string field, std::string what)
      : kind_(kind), source_(std::move(source)), field_(std::move(field)), what_(std::move(what)) {}

  ErrorKind kind() const { return kind_; }
  const std::string& source() const { return source_; }  // file path or label; may be empty
  const std::string& field() const { return field_; }    // field path; may be empty
  const std::string& what() const { return what_; }      // what is wrong, expected vs found

  // "<source>: <field>: <what>", leaving out the empty parts.
  std::string message() const;

  // The same error, seen from an enclosing source (e.g. a .pts file named by a dataset manifest).
  Error with_source(std::string source) const;

  bool operator==(const Error&) const = default;

 private:
  ErrorKind kind_;
  std::string source_;
  std::string field_;
  std::string what_;
};

// An empty success value, for Result<Ok>.
struct Ok {
  bool operator==(const Ok&) const = default;
};

// Either a T or an Error. Accessing the wrong alternative is a programmer error: it prints the
// error held and aborts.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    check();
    return std::get<0>(v_);
  }
  T& value() & {
    check();
    return std::get<0>(v_);
  }
  T&& value() && {
    check();
    return std::get<0>(std::move(v_));
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  const Error& error() const {
    AVATEER_CHECK(!ok()) << "avateer::Result::error() called on a success value";
    return std::get<1>(v_);
  }

 private:
  void check() const { AVATEER_CHECK(ok()) << "avateer::Result::value() called on an error: " << std::get<1>(v_).message(); }
  std::variant<T, Error> v_;
};

using Status = Result<Ok>;

}  // namespace avateer
