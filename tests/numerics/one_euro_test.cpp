// The One Euro filter (unit).
#include "avateer/numerics/one_euro.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

namespace avateer::numerics {
namespace {

TEST(OneEuro, AlphaMatchesTheFormula) {
  // tau = 1 / (2 pi f); a = 1 / (1 + tau / T).
  const double tau = 1.0 / (2 * M_PI * 1.0);
  EXPECT_NEAR(one_euro_alpha(2 * M_PI * 0.04, 1.0), 1.0 / (1.0 + tau / 0.04), 1e-15);
  EXPECT_GT(one_euro_alpha(2 * M_PI * 0.04, 10.0), one_euro_alpha(2 * M_PI * 0.04, 1.0));  // a higher cutoff follows faster
}

TEST(OneEuro, FirstSamplePassesAndAConstantStays) {
  OneEuroFilter f({.min_cutoff_hz = 1.0, .beta = 0.5});
  EXPECT_EQ(f.filter(3.5, 0.0), 3.5);
  for (int i = 1; i < 50; ++i) EXPECT_NEAR(f.filter(3.5, i * 0.04), 3.5, 1e-12);
}

TEST(OneEuro, ScalarStepIsLowPassed) {
  OneEuroFilter f({.min_cutoff_hz = 1.0, .beta = 0.0});
  f.filter(0.0, 0.0);
  const double a = one_euro_alpha(2 * M_PI * 0.04, 1.0);
  EXPECT_NEAR(f.filter(1.0, 0.04), a, 1e-12);  // beta 0: a plain exponential smoother
  EXPECT_NEAR(f.filter(1.0, 0.08), a + (1 - a) * a, 1e-12);
}

TEST(OneEuro, ValidateNamesTheField) {
  EXPECT_TRUE(validate(OneEuroParams{}));
  auto bad = validate(OneEuroParams{.min_cutoff_hz = 0});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "min_cutoff_hz");
  EXPECT_EQ(validate(OneEuroParams{.beta = -1}).error().field(), "beta");
  EXPECT_EQ(validate(OneEuroParams{.derivative_cutoff_hz = NAN}).error().field(), "derivative_cutoff_hz");
}

// A 1-vector filters exactly as the scalar filter (its norm is the absolute value).
TEST(OneEuro, AVectorOfOneFiltersAsTheScalar) {
  const OneEuroParams p{.min_cutoff_hz = 1.0, .beta = 0.7};
  OneEuroFilter scalar(p);
  scalar.filter(0.0, 0.0);
  Eigen::Matrix<double, 1, 1> value = Eigen::Matrix<double, 1, 1>::Zero(), derivative = value;
  for (int i = 1; i < 20; ++i) {
    const double x = std::sin(0.3 * i) * 5;
    const auto step = one_euro_time_step(i * 0.04 - (i - 1) * 0.04, p.derivative_cutoff_hz);  // the scalar filter's period
    value = one_euro_update(Eigen::Matrix<double, 1, 1>(x), value, derivative, step, p.min_cutoff_hz, p.beta);
    EXPECT_EQ(value(0), scalar.filter(x, i * 0.04));
  }
}

// speed_scale divides the speed's units: a signal ten times larger with speed_scale 1/10 is
// filtered as the original, ten times larger.
TEST(OneEuro, SpeedScaleMakesBetaUnitFree) {
  const auto step = one_euro_time_step(0.04f, 1.0f);
  Eigen::Vector2f v1 = Eigen::Vector2f::Zero(), d1 = v1, v10 = v1, d10 = v1;
  for (int i = 1; i < 30; ++i) {
    const Eigen::Vector2f x(std::cos(0.2f * i), std::sin(0.1f * i));
    v1 = one_euro_update(x, v1, d1, step, 1.0f, 2.0f);
    v10 = one_euro_update(Eigen::Vector2f(10 * x), v10, d10, step, 1.0f, 2.0f, 0.1f);
    EXPECT_NEAR((v10 / 10 - v1).norm(), 0, 1e-5);
  }
}

}  // namespace
}  // namespace avateer::numerics
