// avateer/data_schema/check.h — AVATEER_CHECK, for programmer errors (result.h is for the rest).
//
// A broken precondition that only a bug in the calling code can cause (a size that does not
// match, an index out of range, a moved-from object) is not an Error to return: the program
// stops, saying where and why.
//
//   AVATEER_CHECK(rows == n) << "projected has " << rows << " rows, the topology has " << n;
//
// When the condition is false, one line goes to stderr, then std::abort():
//   avateer: check failed: rows == n (blendshapes/src/topology.cpp:31): projected has 3 rows, ...
// When it is true, nothing after << is evaluated. Input a user can get wrong (a file, a packet,
// an option) never reaches a check: it is validated and returned as an Error first.
#pragma once

#include <sstream>

namespace avateer::detail {

// Collects the message; its destructor prints it and aborts.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  [[noreturn]] ~CheckFailure();
  template <class T>
  CheckFailure& operator<<(const T& value) {
    message_ << value;
    return *this;
  }

 private:
  std::ostringstream message_;
};

// Turns `CheckFailure& << ...` into void, so both branches of the macro's ?: have one type.
struct CheckVoidify {
  void operator&(const CheckFailure&) const {}
};

}  // namespace avateer::detail

#define AVATEER_CHECK(condition) \
  (condition) ? (void)0 : ::avateer::detail::CheckVoidify() & ::avateer::detail::CheckFailure(__FILE__, __LINE__, #condition)
