// The fit's point residuals and their analytic derivatives (fit_sparse_cost.h).
#include "fit_sparse_cost.h"

#include <ceres/jet.h>

#include <cmath>

#include "avateer/blendshapes/fit_sparse.h"

namespace avateer::face::fit_cost {

void evaluate(const Points& points, Eigen::Index first, Eigen::Index count, double const* const* params, double* residuals, double** jacobians) {
  const Eigen::Index k = points.shapes();
  const double* aa = params[0];
  const Eigen::Map<const Eigen::Vector3d> t(params[1]);
  const double s = params[2][0], f = params[3][0];

  // R and dR / d aa_i, by rotating the three axes with fit_model::rotate on dual numbers (the
  // same formula, and the same small-angle branch, as the reference model).
  using Jet = ceres::Jet<double, 3>;
  const Jet aa_jet[3] = {Jet(aa[0], 0), Jet(aa[1], 1), Jet(aa[2], 2)};
  Eigen::Matrix3d r;
  Eigen::Matrix3d dr[3];
  for (int c = 0; c < 3; ++c) {
    const Jet axis[3] = {Jet(c == 0 ? 1.0 : 0.0), Jet(c == 1 ? 1.0 : 0.0), Jet(c == 2 ? 1.0 : 0.0)};
    Jet out[3];
    fit_model::rotate(aa_jet, axis, out);
    for (int row = 0; row < 3; ++row) {
      r(row, c) = out[row].a;
      for (int i = 0; i < 3; ++i) dr[i](row, c) = out[row].v[i];
    }
  }

  const bool pinhole = points.camera.model == schema::CameraModel::kPinhole;
  const double cx = points.camera.principal_px.x(), cy = points.camera.principal_px.y();
  const bool want = jacobians != nullptr;
  const Eigen::Index rows = 2 * count;
  Eigen::VectorXd x_all;
  if (k > 0) {
    // All solved vertices of the run at once: base + D w, one matrix-vector product.
    x_all = points.deltas.middleRows(3 * first, 3 * count) * Eigen::Map<const Eigen::VectorXd>(params[4], k);
  }
  for (Eigen::Index n = 0; n < count; ++n) {
    const Eigen::Index j = first + n;
    Eigen::Vector3d x = points.base.col(j);
    if (k > 0) x += x_all.segment<3>(3 * n);
    const Eigen::Vector3d rx = r * x;
    const Eigen::Vector3d c = s * rx + t;
    // Pixel and its derivative with respect to c (2 x 3) and to the focal (2).
    Eigen::Vector2d pixel, dpix_df;
    Eigen::Matrix<double, 2, 3> dpix_dc = Eigen::Matrix<double, 2, 3>::Zero();
    if (pinhole) {
      const double depth = std::abs(c.z());
      const bool clamped = depth < 1e-12;  // projection.h: max(|depth|, 1e-12)
      const double d = clamped ? 1e-12 : depth;
      const double dd_dcz = clamped ? 0.0 : (c.z() > 0 ? 1.0 : -1.0);
      pixel << cx + f * c.x() / d, cy - f * c.y() / d;
      dpix_df << c.x() / d, -c.y() / d;
      dpix_dc(0, 0) = f / d;
      dpix_dc(0, 2) = -f * c.x() / (d * d) * dd_dcz;
      dpix_dc(1, 1) = -f / d;
      dpix_dc(1, 2) = f * c.y() / (d * d) * dd_dcz;
    } else {
      pixel << cx + f * c.x(), cy - f * c.y();
      dpix_df << c.x(), -c.y();
      dpix_dc(0, 0) = f;
      dpix_dc(1, 1) = -f;
    }
    const double w = points.sqrt_weight(j);
    residuals[2 * n] = (pixel.x() - points.observed(0, j)) * w;
    residuals[2 * n + 1] = (pixel.y() - points.observed(1, j)) * w;
    if (!want) continue;
    const Eigen::Matrix<double, 2, 3> p = w * dpix_dc;
    if (jacobians[0] != nullptr) {
      Eigen::Matrix3d drx;  // d(R x) / d aa, column i
      for (int i = 0; i < 3; ++i) drx.col(i) = dr[i] * x;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(jacobians[0], rows, 3).middleRows<2>(2 * n) = s * p * drx;
    }
    if (jacobians[1] != nullptr)
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(jacobians[1], rows, 3).middleRows<2>(2 * n) = p;
    if (jacobians[2] != nullptr) {
      const Eigen::Vector2d js = p * rx;
      jacobians[2][2 * n] = js.x();
      jacobians[2][2 * n + 1] = js.y();
    }
    if (jacobians[3] != nullptr) {
      jacobians[3][2 * n] = w * dpix_df.x();
      jacobians[3][2 * n + 1] = w * dpix_df.y();
    }
    if (k > 0 && jacobians[4] != nullptr) {
      const Eigen::Matrix<double, 2, 3> m = s * p * r;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[4], rows, k).middleRows<2>(2 * n) =
          m * points.deltas.middleRows<3>(3 * j);
    }
  }
}

}  // namespace avateer::face::fit_cost
