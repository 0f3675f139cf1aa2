// Weighted GPA and PCA (shape_model.h).
#include "avateer/trainer/shape_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

namespace avateer::trainer {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "train_shape_model", field, what); }

}  // namespace

Result<asm_core::ShapeModel> train_shape_model(const std::vector<Eigen::MatrixX2d>& shapes, const Eigen::VectorXd& weights,
                                               const ShapeModelOptions& options) {
  if (!(options.variance_share > 0 && options.variance_share <= 1)) {
    return invalid("options.variance_share", "expected 0 < share <= 1, found " + std::to_string(options.variance_share));
  }
  if (options.max_modes < 0) return invalid("options.max_modes", "expected >= 0, found " + std::to_string(options.max_modes));
  if (!(options.clamp_sigmas > 0)) return invalid("options.clamp_sigmas", "expected > 0, found " + std::to_string(options.clamp_sigmas));
  ProcrustesOptions procrustes = options.procrustes;
  procrustes.weights = weights;
  Result<ProcrustesResult> g = align_shapes(shapes, procrustes);
  if (!g) return g.error();
  const Eigen::Index n = g->mean.rows(), dim = 2 * n;
  const Eigen::Index count = static_cast<Eigen::Index>(shapes.size());
  Eigen::VectorXd mean(dim);
  for (Eigen::Index i = 0; i < n; ++i) mean[2 * i] = g->mean(i, 0), mean[2 * i + 1] = g->mean(i, 1);
  // Rows: tangent-space deviations from the mean.
  Eigen::MatrixXd x(count, dim);
  const double mm = mean.squaredNorm();
  for (Eigen::Index k = 0; k < count; ++k) {
    const Eigen::MatrixX2d& a = g->aligned[static_cast<std::size_t>(k)];
    Eigen::VectorXd v(dim);
    for (Eigen::Index i = 0; i < n; ++i) v[2 * i] = a(i, 0), v[2 * i + 1] = a(i, 1);
    const double dot = v.dot(mean);
    if (dot > 0) v *= mm / dot;
    x.row(k) = (v - mean).transpose();
  }
  const double denom = static_cast<double>(std::max<Eigen::Index>(count - 1, 1));
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;  // dim x K, descending
  if (count <= dim) {
    const Eigen::MatrixXd gram = (x * x.transpose()) / denom;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(gram);
    values = es.eigenvalues().reverse();
    const Eigen::MatrixXd u = es.eigenvectors().rowwise().reverse();
    vectors = x.transpose() * u;  // columns scaled below
    for (Eigen::Index c = 0; c < vectors.cols(); ++c) {
      const double len = vectors.col(c).norm();
      if (len > 0) vectors.col(c) /= len;
    }
  } else {
    const Eigen::MatrixXd cov = (x.transpose() * x) / denom;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov);
    values = es.eigenvalues().reverse();
    vectors = es.eigenvectors().rowwise().reverse();
  }
  const double top = values.size() > 0 ? std::max(values[0], 0.0) : 0.0;
  double total = 0;
  Eigen::Index usable = 0;
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    if (values[k] > 1e-12 * top && values[k] > 0) {
      total += values[k];
      usable = k + 1;
    } else {
      break;
    }
  }
  Eigen::Index keep = 0;
  double acc = 0;
  while (keep < usable && acc < options.variance_share * total * (1 - 1e-12)) acc += values[keep++];
  if (options.max_modes > 0) keep = std::min<Eigen::Index>(keep, options.max_modes);
  asm_core::ShapeModel m;
  m.mean = mean;
  m.eigenvalues = values.head(keep);
  m.eigenvectors = vectors.leftCols(keep);
  m.clamp_sigmas = options.clamp_sigmas;
  // Re-orthonormalise (the Gram route loses a little orthogonality to rounding).
  for (Eigen::Index c = 0; c < keep; ++c) {
    for (Eigen::Index p = 0; p < c; ++p) m.eigenvectors.col(c) -= m.eigenvectors.col(p).dot(m.eigenvectors.col(c)) * m.eigenvectors.col(p);
    m.eigenvectors.col(c).normalize();
  }
  for (Eigen::Index c = 0; c < keep; ++c) {
    Eigen::Index at = 0;
    m.eigenvectors.col(c).cwiseAbs().maxCoeff(&at);
    if (m.eigenvectors(at, c) < 0) m.eigenvectors.col(c) *= -1;
  }
  return m;
}

}  // namespace avateer::trainer
