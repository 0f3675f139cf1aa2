// The fit's analytic residuals and derivatives (private: blendshapes/src/fit_sparse_cost.h): the
// residuals are fit_model::project_point's, and every Jacobian block equals central differences
// of the residuals, for both cameras, with and without shapes, at a general rotation and at zero
// (the small-angle branch), and for a run of points in the middle of the set.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "avateer/blendshapes/fit_sparse.h"
#include "fit_sparse_cost.h"

namespace avateer::face {
namespace {

fit_cost::Points random_points(int p, int k, schema::CameraModel model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  fit_cost::Points pts;
  pts.base.resize(3, p);
  for (int j = 0; j < p; ++j) pts.base.col(j) = Eigen::Vector3d(0.07 * u(rng), 0.09 * u(rng), 0.05 + 0.04 * u(rng));
  pts.deltas.resize(3 * p, k);
  for (int r = 0; r < 3 * p; ++r) {
    for (int c = 0; c < k; ++c) pts.deltas(r, c) = 0.01 * u(rng);
  }
  pts.observed.resize(2, p);
  pts.sqrt_weight.resize(p);
  for (int j = 0; j < p; ++j) {
    pts.observed.col(j) = Eigen::Vector2d(320 + 100 * u(rng), 240 + 100 * u(rng));
    pts.sqrt_weight(j) = 0.5 + 0.5 * (u(rng) + 1);
  }
  pts.camera.model = model;
  pts.camera.principal_px = {319.5, 239.5};
  return pts;
}

// Residuals of points first .. first + count - 1 at parameters `params` (blocks as fit_cost).
Eigen::VectorXd residuals(const fit_cost::Points& pts, Eigen::Index first, Eigen::Index count, std::vector<std::vector<double>>& params) {
  std::vector<const double*> p;
  for (const auto& b : params) p.push_back(b.data());
  Eigen::VectorXd r(2 * count);
  fit_cost::evaluate(pts, first, count, p.data(), r.data(), nullptr);
  return r;
}

void check_derivatives(schema::CameraModel model, int k, const Eigen::Vector3d& aa, Eigen::Index first, Eigen::Index count) {
  SCOPED_TRACE(::testing::Message() << (model == schema::CameraModel::kPinhole ? "pinhole" : "weak") << ", K " << k << ", angle " << aa.norm()
                                    << ", points " << first << " + " << count);
  std::mt19937 rng(7);
  const int p = 9;
  const fit_cost::Points pts = random_points(p, k, model, rng);
  const bool pinhole = model == schema::CameraModel::kPinhole;
  std::vector<std::vector<double>> params = {
      {aa.x(), aa.y(), aa.z()}, {0.01, -0.02, pinhole ? -0.6 : 0.0}, {pinhole ? 1.0 : 1.3}, {pinhole ? 800.0 : 2000.0}};
  if (k > 0) {
    std::vector<double> w(static_cast<std::size_t>(k));
    for (int c = 0; c < k; ++c) w[static_cast<std::size_t>(c)] = 0.1 * (c + 1) - 0.25;
    params.push_back(w);
  }

  // The residuals are the reference model's.
  const Eigen::VectorXd r0 = residuals(pts, first, count, params);
  for (Eigen::Index n = 0; n < count; ++n) {
    const Eigen::Index j = first + n;
    Eigen::Vector3d x = pts.base.col(j);
    for (int c = 0; c < k; ++c) x += pts.deltas.block<3, 1>(3 * j, c) * params[4][static_cast<std::size_t>(c)];
    double pixel[2];
    fit_model::project_point(params[0].data(), params[1].data(), params[2][0], params[3][0], x.data(), pts.camera, pixel);
    EXPECT_NEAR(r0(2 * n), (pixel[0] - pts.observed(0, j)) * pts.sqrt_weight(j), 1e-9);
    EXPECT_NEAR(r0(2 * n + 1), (pixel[1] - pts.observed(1, j)) * pts.sqrt_weight(j), 1e-9);
  }

  // Analytic Jacobians against central differences, block by block.
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac;
  std::vector<double*> jp;
  for (const auto& b : params) jac.emplace_back(2 * count, static_cast<Eigen::Index>(b.size()));
  for (auto& j : jac) jp.push_back(j.data());
  std::vector<const double*> pp;
  for (const auto& b : params) pp.push_back(b.data());
  Eigen::VectorXd r1(2 * count);
  fit_cost::evaluate(pts, first, count, pp.data(), r1.data(), jp.data());
  EXPECT_LT((r1 - r0).cwiseAbs().maxCoeff(), 1e-12);
  const char* names[] = {"rotation", "translation", "scale", "focal", "weights"};
  for (std::size_t b = 0; b < params.size(); ++b) {
    for (std::size_t c = 0; c < params[b].size(); ++c) {
      const double h = 1e-6 * std::max(1.0, std::abs(params[b][c]));
      const double keep = params[b][c];
      params[b][c] = keep + h;
      const Eigen::VectorXd plus = residuals(pts, first, count, params);
      params[b][c] = keep - h;
      const Eigen::VectorXd minus = residuals(pts, first, count, params);
      params[b][c] = keep;
      const Eigen::VectorXd numeric = (plus - minus) / (2 * h);
      const Eigen::VectorXd analytic = jac[b].col(static_cast<Eigen::Index>(c));
      EXPECT_LT((numeric - analytic).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, numeric.cwiseAbs().maxCoeff()))
          << names[b] << "[" << c << "]: numeric " << numeric.transpose() << " analytic " << analytic.transpose();
    }
  }
}

TEST(FitSparseCost, AnalyticDerivativesEqualNumericalOnes) {
  for (const auto model : {schema::CameraModel::kPinhole, schema::CameraModel::kWeakPerspective}) {
    for (const int k : {0, 3}) {
      check_derivatives(model, k, Eigen::Vector3d(0.2, -0.5, 0.1), 0, 9);
      check_derivatives(model, k, Eigen::Vector3d(0.2, -0.5, 0.1), 3, 4);
    }
  }
}

TEST(FitSparseCost, DerivativesAtZeroRotation) {
  // The small-angle branch of fit_model::rotate: R = I + [aa]x, whose derivative at 0 is exact.
  check_derivatives(schema::CameraModel::kPinhole, 2, Eigen::Vector3d::Zero(), 0, 9);
  check_derivatives(schema::CameraModel::kWeakPerspective, 2, Eigen::Vector3d::Zero(), 0, 9);
}

}  // namespace
}  // namespace avateer::face
