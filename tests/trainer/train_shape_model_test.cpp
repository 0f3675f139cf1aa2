// The point distribution model (trainer/shape_model.h).
#include <gtest/gtest.h>

#include <random>

#include "avateer/asm_core/search.h"
#include "avateer/trainer/shape_model.h"

namespace avateer::trainer {
namespace {

// Shapes made of a base plus two known modes, each under a random similarity.
std::vector<Eigen::MatrixX2d> two_mode_shapes(int count, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  const int n = 20;
  Eigen::MatrixX2d base(n, 2), m1(n, 2), m2(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * 3.14159265358979 * i / n;
    base.row(i) << std::cos(t), 1.3 * std::sin(t);
    m1.row(i) << 0.1 * std::cos(2 * t), 0;
    m2.row(i) << 0, 0.05 * std::sin(3 * t);
  }
  std::vector<Eigen::MatrixX2d> out;
  for (int k = 0; k < count; ++k) {
    Eigen::MatrixX2d s = base + g(rng) * m1 + g(rng) * m2;
    const numerics::Similarity2d t{40 * std::cos(0.1 * g(rng)), 40 * std::sin(0.1 * g(rng)), {100 + g(rng), 80 + g(rng)}};
    out.push_back(t.apply(s));
  }
  return out;
}

TEST(TrainShapeModel, FindsTheTwoModesOfSyntheticShapes) {
  std::mt19937 rng(1);
  const auto shapes = two_mode_shapes(200, rng);
  Result<asm_core::ShapeModel> m = train_shape_model(shapes, {}, {.variance_share = 0.999});
  ASSERT_TRUE(m) << m.error().message();
  EXPECT_EQ(m->mode_count(), 2);
  // Model frame: centred, unit RMS radius; orthonormal modes; descending eigenvalues.
  const Eigen::MatrixX2d mean = asm_core::model_shape(*m, Eigen::VectorXd::Zero(2));
  EXPECT_LT(mean.colwise().mean().norm(), 1e-9);
  EXPECT_NEAR(std::sqrt(mean.rowwise().squaredNorm().mean()), 1.0, 1e-9);
  EXPECT_LT((m->eigenvectors.transpose() * m->eigenvectors - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-9);
  EXPECT_GT(m->eigenvalues[0], m->eigenvalues[1]);
  // A share below the first mode's keeps one mode; max_modes caps.
  const double share = m->eigenvalues[0] / m->eigenvalues.sum();
  EXPECT_EQ(train_shape_model(shapes, {}, {.variance_share = 0.9 * share})->mode_count(), 1);
  EXPECT_EQ(train_shape_model(shapes, {}, {.variance_share = 0.999, .max_modes = 1})->mode_count(), 1);
}

TEST(TrainShapeModel, GramAndCovarianceRoutesAgree) {
  std::mt19937 rng(2);
  const auto many = two_mode_shapes(60, rng);                                // 60 shapes > 40 values: covariance route
  const std::vector<Eigen::MatrixX2d> few(many.begin(), many.begin() + 30);  // 30 < 40: Gram route
  auto a = train_shape_model(few, {}, {.variance_share = 0.999});
  ASSERT_TRUE(a);
  std::vector<Eigen::MatrixX2d> doubled = few;
  doubled.insert(doubled.end(), few.begin(), few.end());  // same distribution, 60 shapes
  auto b = train_shape_model(doubled, {}, {.variance_share = 0.999});
  ASSERT_TRUE(b);
  ASSERT_EQ(a->mode_count(), b->mode_count());
  EXPECT_LT((a->mean - b->mean).norm(), 1e-9);
  EXPECT_LT((a->eigenvectors - b->eigenvectors).norm(), 1e-6);
  // Same shapes, covariance over (S-1): doubling S changes it by (S-1)/(2S-1) * 2.
  EXPECT_NEAR(b->eigenvalues[0] / a->eigenvalues[0], 2.0 * 29 / 59, 1e-9);
}

TEST(TrainShapeModel, WeightsChangeTheAlignmentAndRefuseBadInput) {
  std::mt19937 rng(3);
  const auto shapes = two_mode_shapes(50, rng);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(20);
  w.head(5).setConstant(10);
  auto weighted = train_shape_model(shapes, w);
  ASSERT_TRUE(weighted) << weighted.error().message();
  auto plain = train_shape_model(shapes, {});
  EXPECT_GT((weighted->mean - plain->mean).norm(), 1e-6);
  EXPECT_FALSE(train_shape_model(shapes, Eigen::VectorXd::Ones(3)));
  EXPECT_FALSE(train_shape_model({shapes[0]}, {}));
  EXPECT_FALSE(train_shape_model(shapes, {}, {.variance_share = 0}));
}

TEST(TrainShapeModel, ConformRecoversAGeneratedShape) {
  std::mt19937 rng(4);
  const auto shapes = two_mode_shapes(100, rng);
  auto m = train_shape_model(shapes, {}, {.variance_share = 0.999});
  ASSERT_TRUE(m);
  Eigen::VectorXd b(2);
  b << 1.5 * std::sqrt(m->eigenvalues[0]), -std::sqrt(m->eigenvalues[1]);
  const numerics::Similarity2d t{30 * std::cos(0.3), 30 * std::sin(0.3), {50, 60}};
  const Eigen::MatrixX2d target = t.apply(asm_core::model_shape(*m, b));
  auto c = asm_core::conform_to_model(*m, target, {}, 3.0, 10);
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_LT(numerics::rms_distance(c->shape, target), 1e-6);
  EXPECT_LT((c->b - b).norm(), 1e-6);
  // Clamping: a shape far out along mode 0 comes back to 3 sigma.
  Eigen::VectorXd far = b;
  far[0] = 10 * std::sqrt(m->eigenvalues[0]);
  auto clamped = asm_core::conform_to_model(*m, t.apply(asm_core::model_shape(*m, far)), {}, 3.0, 10);
  ASSERT_TRUE(clamped);
  EXPECT_NEAR(clamped->b[0], 3 * std::sqrt(m->eigenvalues[0]), 1e-6 * std::sqrt(m->eigenvalues[0]) + 1e-3 * std::sqrt(m->eigenvalues[0]));
}

}  // namespace
}  // namespace avateer::trainer
