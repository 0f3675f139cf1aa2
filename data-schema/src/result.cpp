#include "avateer/data_schema/result.h"

namespace avateer {

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kIo: return "io";
    case ErrorKind::kParse: return "parse";
    case ErrorKind::kInvalid: return "invalid";
    case ErrorKind::kVersion: return "version";
    case ErrorKind::kChecksum: return "checksum";
    case ErrorKind::kTooLarge: return "too large";
    case ErrorKind::kUnsupported: return "unsupported";
  }
  return "unknown";
}

std::string Error::message() const {
  std::string m;
  if (!source_.empty()) m += source_ + ": ";
  if (!field_.empty()) m += field_ + ": ";
  m += what_;
  return m;
}

Error Error::with_source(std::string source) const { return Error(kind_, std::move(source), field_, what_); }

}  // namespace avateer
