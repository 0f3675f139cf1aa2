// The ridge regression of the cascade training (cascade_training.h, step 2), and the NME it labels
// the off-face test with.
//
// With F descriptor values and S samples, the primal form solves the F x F system
//   (X_c X_c^T + lambda I) W = X_c Y_c^T                   (S >= F)
// and the dual form the S x S one, W = X_c (X_c^T X_c + lambda I)^-1 Y_c^T (S < F): the same W.
// X_c, Y_c are the weighted-centred descriptors and targets (scaled by sqrt(w) when weighted);
// lambda = ridge trace(X_c X_c^T) / F in both. The big products are accumulated in float, in a
// fixed number of parts run on up to `threads` threads (so the sums, and W, do not depend on the
// thread count), then solved in double by Cholesky.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "cascade_internal.h"

namespace avateer::trainer::detail {
namespace {

constexpr int kParts = 2;

// sum over kParts of the lower triangle of A_p A_p^T, A_p = the columns [begin_p, end_p) of a
// (rank-k update per part, Eigen's SYRK), as double.
Eigen::MatrixXd gram(const Eigen::MatrixXf& a, int threads) {
  const Eigen::Index rows = a.rows(), cols = a.cols();
  std::vector<Eigen::MatrixXf> part(kParts);
  parallel_ranges(kParts, threads, [&](int first, int last, int) {
    for (int p = first; p < last; ++p) {
      const Eigen::Index begin = cols * p / kParts, end = cols * (p + 1) / kParts;
      part[static_cast<std::size_t>(p)].setZero(rows, rows);
      if (end > begin) part[static_cast<std::size_t>(p)].selfadjointView<Eigen::Lower>().rankUpdate(a.middleCols(begin, end - begin));
    }
  });
  Eigen::MatrixXd out = part[0].cast<double>();
  for (int p = 1; p < kParts; ++p) out += part[static_cast<std::size_t>(p)].cast<double>();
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
  Eigen::VectorXd mx = Eigen::VectorXd::Zero(f), my = Eigen::VectorXd::Zero(u);
  for (Eigen::Index j = 0; j < s; ++j) {
    const double w = weighted ? weights[j] : 1.0;
    mx += w * x.col(j).cast<double>();
    my += w * y.col(j).cast<double>();
  }
  mx /= sw;
  my /= sw;
  // The centred (and weighted) copies.
  Eigen::MatrixXf xc = x.colwise() - mx.cast<float>();
  Eigen::MatrixXf yc = y.colwise() - my.cast<float>();
  if (weighted) {
    const Eigen::RowVectorXf sq = weights.cwiseSqrt().cast<float>().transpose();
    xc.array().rowwise() *= sq.array();
    yc.array().rowwise() *= sq.array();
  }
  Eigen::MatrixXd out(f + 1, u);
  if (s >= f) {
    Eigen::MatrixXd g = gram(xc, threads);
    const double lambda = ridge * g.diagonal().sum() / static_cast<double>(f);
    g.diagonal().array() += std::max(lambda, 1e-12);
    const Eigen::MatrixXd c = (xc * yc.transpose()).cast<double>();
    Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(g);
    if (llt.info() != Eigen::Success) {
      return Error(ErrorKind::kInvalid, "ridge_regression", "descriptors", "the regularised Gram matrix is not positive definite");
    }
    out.topRows(f) = llt.solve(c);
  } else {
    const Eigen::MatrixXf xt = xc.transpose();
    Eigen::MatrixXd k = gram(xt, threads);  // X_c^T X_c, S x S
    const double lambda = ridge * k.diagonal().sum() / static_cast<double>(f);
    k.diagonal().array() += std::max(lambda, 1e-12);
    Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(k);
    if (llt.info() != Eigen::Success) {
      return Error(ErrorKind::kInvalid, "ridge_regression", "descriptors", "the regularised kernel matrix is not positive definite");
    }
    const Eigen::MatrixXf a = llt.solve(yc.transpose().cast<double>()).cast<float>();  // S x U
    out.topRows(f) = (xc * a).cast<double>();
  }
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
