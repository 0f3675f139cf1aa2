// AVATEER_CHECK's failure path: one line on stderr, then abort.
#include "avateer/data_schema/check.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace avateer::detail {

CheckFailure::CheckFailure(const char* file, int line, const char* condition) {
  message_ << "avateer: check failed: " << condition << " (" << file << ":" << line << "): ";
}

CheckFailure::~CheckFailure() {
  const std::string text = message_.str() + "\n";
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
  std::abort();
}

}  // namespace avateer::detail
