#include <gtest/gtest.h>

#include <random>

#include "avateer/trainer/import_ibug.h"
#include "avateer/trainer/procrustes.h"

namespace avateer::trainer {
namespace {

TEST(Procrustes, SimilarCopiesOfOneShapeAlignExactly) {
  std::mt19937 rng(2);
  std::normal_distribution<double> g(0, 1);
  Eigen::MatrixX2d base(68, 2);
  for (int i = 0; i < 68; ++i) base.row(i) << g(rng), g(rng);
  std::vector<Eigen::MatrixX2d> shapes;
  for (int k = 0; k < 12; ++k) {
    numerics::Similarity2d t{(1 + 0.3 * k) * std::cos(0.2 * k), (1 + 0.3 * k) * std::sin(0.2 * k), {5.0 * k, -2.0 * k}};
    shapes.push_back(t.apply(base));
  }
  auto r = align_shapes(shapes);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_LT(r->rms_residual, 1e-9);
  EXPECT_LT(r->mean.colwise().mean().norm(), 1e-12);
  EXPECT_NEAR(std::sqrt(r->mean.rowwise().squaredNorm().mean()), 1.0, 1e-12);
  for (const auto& a : r->aligned) EXPECT_LT(numerics::rms_distance(a, r->mean), 1e-9);
}

TEST(Procrustes, NoisyShapesConvergeToTheTrueMean) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0, 1), noise(0, 0.01);
  Eigen::MatrixX2d base(30, 2);
  for (int i = 0; i < 30; ++i) base.row(i) << g(rng), g(rng);
  std::vector<Eigen::MatrixX2d> shapes;
  for (int k = 0; k < 200; ++k) {
    Eigen::MatrixX2d s = base;
    for (int i = 0; i < 30; ++i) s.row(i) += Eigen::RowVector2d(noise(rng), noise(rng));
    numerics::Similarity2d t{2 * std::cos(k * 0.1), 2 * std::sin(k * 0.1), {k * 1.0, 3.0}};
    shapes.push_back(t.apply(s));
  }
  auto r = align_shapes(shapes);
  ASSERT_TRUE(r);
  EXPECT_LT(r->iterations, 100);
  // The mean equals the base shape up to a similarity, to within the noise averaged over 200 shapes.
  auto to_base = numerics::fit_similarity_2d(r->mean, base).value();
  const double rel =
      numerics::rms_distance(to_base.apply(r->mean), base) / std::sqrt((base.rowwise() - base.colwise().mean()).rowwise().squaredNorm().mean());
  EXPECT_LT(rel, 0.01);
}

TEST(Procrustes, RefusesBadInput) {
  EXPECT_FALSE(align_shapes({}));
  EXPECT_FALSE(align_shapes({Eigen::MatrixX2d::Random(5, 2), Eigen::MatrixX2d::Random(6, 2)}));
  EXPECT_FALSE(align_shapes({Eigen::MatrixX2d::Random(5, 2), Eigen::MatrixX2d::Zero(5, 2)}));
}

TEST(ImportIbug, GroupsKeepVideoClipsWhole) {
  EXPECT_EQ(group_of("300vw/001_000006.jpg"), "300vw/001");
  EXPECT_EQ(group_of("300vw/001_000009.jpg"), "300vw/001");
  EXPECT_EQ(group_of("helen/18489332_4.jpg"), "helen/18489332_4");
  EXPECT_EQ(group_of("lfpw/image_0001.png"), "lfpw/image_0001");
  EXPECT_EQ(group_of("x/clip_12345.png"), "x/clip_12345");  // 5 digits: not a frame number
}

}  // namespace
}  // namespace avateer::trainer
