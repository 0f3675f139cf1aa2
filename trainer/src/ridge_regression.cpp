// The ridge regression of the cascade training (cascade_training.h, step 2), and the NME it labels
// the off-face test with.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "cascade_internal.h"

namespace avateer::trainer::detail {
namespace {

// Fewer samples than descriptor values: the same solution from the S x S system,
// W = X_c (X_c^T X_c + lambda I)^-1 Y_c^T (with weights: X_c and Y_c scaled by sqrt(w)), where
// lambda = ridge trace(X_c^T X_c) / F as in the primal form (the two traces are equal).
Result<Eigen::MatrixXd> dual_ridge(const Eigen::MatrixXf& x, const Eigen::MatrixXf& y, const Eigen::VectorXd& weights,
                                   const Eigen::VectorXd& mx, const Eigen::VectorXd& my, double ridge) {
  const Eigen::Index f = x.rows(), s = x.cols();
  Eigen::MatrixXd xc = x.cast<double>().colwise() - mx;
  Eigen::MatrixXd yc = y.cast<double>().colwise() - my;
  if (weights.size() != 0) {
    const Eigen::RowVectorXd sq = weights.cwiseSqrt().transpose();
    xc.array().rowwise() *= sq.array();
    yc.array().rowwise() *= sq.array();
  }
  Eigen::MatrixXd k = xc.transpose() * xc;
  const double lambda = ridge * k.diagonal().sum() / static_cast<double>(f);
  k.diagonal().array() += std::max(lambda, 1e-12);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success) {
    return Error(ErrorKind::kInvalid, "ridge_regression", "descriptors", "the regularised kernel matrix is not positive definite");
  }
  Eigen::MatrixXd out(f + 1, y.rows());
  out.topRows(f) = xc * llt.solve(yc.transpose());
  out.row(f) = (my - out.topRows(f).transpose() * mx).transpose();
  (void)s;
  if (!out.allFinite()) return Error(ErrorKind::kInvalid, "ridge_regression", "solution", "non-finite");
  return out;
}

}  // namespace

Result<Eigen::MatrixXd> ridge_regression(const Eigen::MatrixXf& x, const Eigen::MatrixXf& y, const Eigen::VectorXd& weights, double ridge,
                                         int threads) {
  const Eigen::Index f = x.rows(), s = x.cols(), u = y.rows();
  if (y.cols() != s || s < 2 || f < 1 || (weights.size() != 0 && weights.size() != s)) {
    return Error(ErrorKind::kInvalid, "ridge_regression", "samples", "expected F x S descriptors and U x S targets, S >= 2");
  }
  const bool weighted = weights.size() != 0;
  const double sw = weighted ? weights.sum() : static_cast<double>(s);
  if (!(sw > 0)) return Error(ErrorKind::kInvalid, "ridge_regression", "weights", "sum to zero");
  // Means (double), then the Gram matrix and the cross products in float, one part per thread over
  // contiguous sample ranges, summed in thread order (deterministic).
  Eigen::VectorXd mx = Eigen::VectorXd::Zero(f), my = Eigen::VectorXd::Zero(u);
  for (Eigen::Index j = 0; j < s; ++j) {
    const double w = weighted ? weights[j] : 1.0;
    mx += w * x.col(j).cast<double>();
    my += w * y.col(j).cast<double>();
  }
  mx /= sw;
  my /= sw;
  if (s < f) return dual_ridge(x, y, weights, mx, my, ridge);
  // A fixed number of parts (not of threads), so the sums and the result do not depend on threads.
  constexpr int parts = 2;
  std::vector<Eigen::MatrixXf> gram(static_cast<std::size_t>(parts)), cross(static_cast<std::size_t>(parts));
  parallel_ranges(parts, threads, [&](int first_part, int last_part, int) {
   for (int t = first_part; t < last_part; ++t) {
    const Eigen::Index begin = s * t / parts, end = s * (t + 1) / parts;
    Eigen::MatrixXf& g = gram[static_cast<std::size_t>(t)];
    Eigen::MatrixXf& c = cross[static_cast<std::size_t>(t)];
    g.setZero(f, f);
    const Eigen::Index len = end - begin;
    if (weighted) {
      Eigen::RowVectorXf sq = weights.segment(begin, len).cwiseSqrt().cast<float>().transpose();
      Eigen::MatrixXf xs = x.middleCols(begin, len).array().rowwise() * sq.array();
      g.selfadjointView<Eigen::Lower>().rankUpdate(xs);
      Eigen::MatrixXf ys = y.middleCols(begin, len).array().rowwise() * sq.array();
      c.noalias() = xs * ys.transpose();
    } else {
      g.selfadjointView<Eigen::Lower>().rankUpdate(x.middleCols(begin, len));
      c.noalias() = x.middleCols(begin, len) * y.middleCols(begin, len).transpose();
    }
   }
  });
  Eigen::MatrixXd gd = gram[0].cast<double>();
  Eigen::MatrixXd cd = cross[0].cast<double>();
  for (int t = 1; t < parts; ++t) {
    if (gram[static_cast<std::size_t>(t)].size() == 0) continue;
    gd += gram[static_cast<std::size_t>(t)].cast<double>();
    cd += cross[static_cast<std::size_t>(t)].cast<double>();
  }
  gram.clear();
  cross.clear();
  // Centre: G_c = G - sw mx mx^T (lower triangle), C_c = C - sw mx my^T.
  for (Eigen::Index c = 0; c < f; ++c) gd.col(c).tail(f - c) -= sw * mx[c] * mx.tail(f - c);
  cd -= sw * mx * my.transpose();
  const double lambda = ridge * gd.diagonal().sum() / static_cast<double>(f);
  gd.diagonal().array() += std::max(lambda, 1e-12);
  Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(gd);
  if (llt.info() != Eigen::Success) {
    return Error(ErrorKind::kInvalid, "ridge_regression", "descriptors", "the regularised Gram matrix is not positive definite");
  }
  Eigen::MatrixXd out(f + 1, u);
  out.topRows(f) = llt.solve(cd);
  out.row(f) = (my - out.topRows(f).transpose() * mx).transpose();
  if (!out.allFinite()) return Error(ErrorKind::kInvalid, "ridge_regression", "solution", "non-finite");
  return out;
}

double nme68(const Eigen::MatrixX2d& shape, const Eigen::MatrixX2d& truth, const std::vector<int>& ibug68) {
  auto at = [&](const Eigen::MatrixX2d& m, int k) -> Eigen::Vector2d {
    const int i = ibug68.empty() ? k : ibug68[static_cast<std::size_t>(k)];
    return m.row(i).transpose();
  };
  const double iod = (at(truth, 36) - at(truth, 45)).norm();
  double sum = 0;
  for (int k = 0; k < 68; ++k) sum += (at(shape, k) - at(truth, k)).norm();
  return 100.0 * sum / 68.0 / std::max(iod, 1e-12);
}

}  // namespace avateer::trainer::detail
