// AVATEER_CHECK: a false condition prints the condition, where, and the streamed values, then
// aborts; a true one evaluates nothing after <<. And Result's own checks go through it.
#include "avateer/data_schema/check.h"

#include <gtest/gtest.h>

#include <string>

#include "avateer/data_schema/result.h"

namespace avateer {
namespace {

int counted(int& calls) {
  ++calls;
  return 7;
}

TEST(CheckDeathTest, AFalseConditionPrintsTheConditionWhereAndTheValues) {
  const int rows = 3, n = 5;
  EXPECT_DEATH(AVATEER_CHECK(rows == n) << "projected has " << rows << " rows, the topology has " << n,
               "check failed: rows == n \\(.*check_test.cpp:[0-9]+\\): projected has 3 rows, the topology has 5");
  EXPECT_DEATH(AVATEER_CHECK(false), "check failed: false");
}

TEST(CheckDeathTest, AResultSaysWhichMisuseItWas) {
  const Result<int> failed = Error(ErrorKind::kInvalid, "a.json", "x", "expected a number");
  EXPECT_DEATH((void)failed.value(), "Result::value\\(\\) called on an error: a.json: x: expected a number");
  const Result<int> fine = 3;
  EXPECT_DEATH((void)fine.error(), "Result::error\\(\\) called on a success value");
}

TEST(Check, ATrueConditionEvaluatesNothingAfterTheStream) {
  int calls = 0;
  AVATEER_CHECK(calls == 0) << counted(calls);
  EXPECT_EQ(calls, 0);
  // It is one expression: safe as the body of an if without braces.
  if (calls == 0)
    AVATEER_CHECK(true) << "unused";
  else
    ADD_FAILURE();
}

}  // namespace
}  // namespace avateer
