// The 2D similarity and its fit (unit).
#include <gtest/gtest.h>

#include <random>

#include "avateer/numerics/similarity_2d.h"

namespace avateer::numerics {
namespace {

Eigen::MatrixX2d random_shape(int n, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 30);
  Eigen::MatrixX2d s(n, 2);
  for (int i = 0; i < n; ++i) s.row(i) << g(rng), g(rng);
  return s;
}

TEST(Similarity2d, RecoversAKnownTransformExactly) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::MatrixX2d from = random_shape(68, rng);
    Similarity2d truth;
    const double s = 0.5 + trial * 0.05, th = -1.5 + trial * 0.06;
    truth.a = s * std::cos(th);
    truth.b = s * std::sin(th);
    truth.t = {10.0 * trial, -3.0};
    auto est = fit_similarity_2d(from, truth.apply(from));
    ASSERT_TRUE(est) << est.error().message();
    EXPECT_NEAR(est->scale(), s, 1e-12);
    EXPECT_NEAR(est->angle(), th, 1e-12);
    EXPECT_LT((est->t - truth.t).norm(), 1e-9);
  }
}

TEST(Similarity2d, LeastSquaresUnderNoiseAndWeights) {
  std::mt19937 rng(9);
  const Eigen::MatrixX2d from = random_shape(100, rng);
  Similarity2d truth;
  truth.a = 1.2;
  truth.b = 0.3;
  truth.t = {5, 6};
  Eigen::MatrixX2d to = truth.apply(from);
  // Corrupt one point badly; with weight 0 on it, the fit is exact again.
  to.row(7) += Eigen::RowVector2d(500, -400);
  auto unweighted = fit_similarity_2d(from, to);
  ASSERT_TRUE(unweighted);
  EXPECT_GT(std::abs(unweighted->a - truth.a) + std::abs(unweighted->b - truth.b), 1e-3);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(100);
  w[7] = 0;
  auto weighted = fit_similarity_2d(from, to, w);
  ASSERT_TRUE(weighted);
  EXPECT_NEAR(weighted->a, truth.a, 1e-12);
  EXPECT_NEAR(weighted->b, truth.b, 1e-12);
}

TEST(Similarity2d, CompositionAndInverse) {
  Similarity2d p{0.8, 0.6, {1, 2}}, q{2.0, -1.0, {-3, 4}};
  std::mt19937 rng(1);
  const Eigen::MatrixX2d x = random_shape(10, rng);
  EXPECT_LT(((p * q).apply(x) - p.apply(q.apply(x))).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(((p * p.inverse()).apply(x) - x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(rms_distance(x, x), 0, 0);
}

TEST(Similarity2d, RefusesDegenerateInput) {
  Eigen::MatrixX2d one(1, 2), same = Eigen::MatrixX2d::Constant(5, 2, 3.0), ok = Eigen::MatrixX2d::Random(5, 2);
  one << 1, 2;
  EXPECT_FALSE(fit_similarity_2d(one, one));
  EXPECT_FALSE(fit_similarity_2d(same, ok));
  EXPECT_FALSE(fit_similarity_2d(ok, Eigen::MatrixX2d::Random(4, 2)));
  Eigen::MatrixX2d nan = ok;
  nan(2, 1) = std::nan("");
  EXPECT_FALSE(fit_similarity_2d(ok, nan));
  EXPECT_FALSE(fit_similarity_2d(ok, ok, Eigen::VectorXd::Zero(5)));
}

// The interleaved fit of the inner loops is the same closed form (its sums run in another order, so
// the two agree to rounding), and fails, leaving its output alone, where there is no spread.
TEST(Similarity, InterleavedFitIsTheMatrixFit) {
  std::mt19937 rng(3);
  const Eigen::MatrixX2d from = random_shape(68, rng), to = random_shape(68, rng);
  Eigen::VectorXd w(68);
  for (int i = 0; i < 68; ++i) w[i] = 0.5 + (i % 7);
  auto interleave = [](const Eigen::MatrixX2d& m) {
    Eigen::VectorXd v(2 * m.rows());
    for (Eigen::Index i = 0; i < m.rows(); ++i) v.segment<2>(2 * i) = m.row(i).transpose();
    return v;
  };
  const Similarity2d matrix = fit_similarity_2d(from, to, w).value();
  Similarity2d interleaved;
  ASSERT_TRUE(fit_similarity_2d_interleaved(interleave(from), interleave(to), w, interleaved));
  EXPECT_NEAR(interleaved.a, matrix.a, 1e-14);
  EXPECT_NEAR(interleaved.b, matrix.b, 1e-14);
  EXPECT_LT((interleaved.t - matrix.t).norm(), 1e-11);
  const Eigen::MatrixX2d same = Eigen::MatrixX2d::Constant(68, 2, 4.0);
  Similarity2d untouched{2, 0, {1, 1}};
  EXPECT_FALSE(fit_similarity_2d_interleaved(interleave(same), interleave(to), w, untouched));
  EXPECT_EQ(untouched, (Similarity2d{2, 0, {1, 1}}));
  EXPECT_FALSE(fit_similarity_2d_interleaved(interleave(from), interleave(to), Eigen::VectorXd::Zero(68), untouched));
}

TEST(Similarity, ErrorsNameTheField) {
  const Eigen::MatrixX2d ok = Eigen::MatrixX2d::Random(5, 2);
  EXPECT_EQ(fit_similarity_2d(ok, Eigen::MatrixX2d::Random(4, 2)).error().field(), "to");
  EXPECT_EQ(fit_similarity_2d(Eigen::MatrixX2d::Constant(5, 2, 1e6), ok).error().field(), "from");
  EXPECT_EQ(fit_similarity_2d(ok, ok, Eigen::VectorXd::Ones(3)).error().field(), "weights");
  Eigen::VectorXd negative = Eigen::VectorXd::Ones(5);
  negative[1] = -1;
  EXPECT_EQ(fit_similarity_2d(ok, ok, negative).error().field(), "weights");
}

}  // namespace
}  // namespace avateer::numerics
