#include "avateer/asm_core/similarity.h"

#include <cmath>
#include <string>

namespace avateer::asm_core {

double Similarity::scale() const { return std::hypot(a, b); }
double Similarity::angle() const { return std::atan2(b, a); }

Eigen::Matrix2d Similarity::linear() const {
  Eigen::Matrix2d m;
  m << a, -b, b, a;
  return m;
}

Eigen::MatrixX2d Similarity::apply(const Eigen::MatrixX2d& shape) const { return (shape * linear().transpose()).rowwise() + t.transpose(); }

Similarity Similarity::inverse() const {
  const double s2 = a * a + b * b;
  Similarity inv;
  inv.a = a / s2;
  inv.b = -b / s2;
  inv.t = -(inv.linear() * t);
  return inv;
}

Similarity Similarity::operator*(const Similarity& o) const {
  Similarity r;
  r.a = a * o.a - b * o.b;
  r.b = a * o.b + b * o.a;
  r.t = linear() * o.t + t;
  return r;
}

Result<Similarity> align_similarity(const Eigen::MatrixX2d& from, const Eigen::MatrixX2d& to, const Eigen::VectorXd& weights) {
  const Eigen::Index n = from.rows();
  auto invalid = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "align_similarity", field, what); };
  if (to.rows() != n) return invalid("to", "expected " + std::to_string(n) + " points, found " + std::to_string(to.rows()));
  if (n < 2) return invalid("from", "needs at least 2 points, found " + std::to_string(n));
  if (weights.size() != 0 && weights.size() != n)
    return invalid("weights", "expected 0 or " + std::to_string(n) + " weights, found " + std::to_string(weights.size()));
  if (!from.allFinite() || !to.allFinite()) return invalid("from/to", "non-finite coordinate");
  const Eigen::VectorXd w = weights.size() == 0 ? Eigen::VectorXd::Ones(n) : weights;
  if ((w.array() < 0).any() || !w.allFinite()) return invalid("weights", "expected finite weights >= 0");
  const double wsum = w.sum();
  if (!(wsum > 0)) return invalid("weights", "all weights are zero");
  const Eigen::RowVector2d cf = (w.transpose() * from) / wsum;
  const Eigen::RowVector2d ct = (w.transpose() * to) / wsum;
  const Eigen::MatrixX2d x = from.rowwise() - cf;
  const Eigen::MatrixX2d y = to.rowwise() - ct;
  double sxx = 0, dot = 0, cross = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    sxx += w[i] * x.row(i).squaredNorm();
    dot += w[i] * (x(i, 0) * y(i, 0) + x(i, 1) * y(i, 1));
    cross += w[i] * (x(i, 0) * y(i, 1) - x(i, 1) * y(i, 0));
  }
  if (!(sxx > 1e-300)) return invalid("from", "all points coincide (zero spread)");
  Similarity s;
  s.a = dot / sxx;
  s.b = cross / sxx;
  s.t = ct.transpose() - s.linear() * cf.transpose();
  return s;
}

double rms_distance(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& b) {
  if (a.rows() == 0) return 0;
  return std::sqrt((a - b).rowwise().squaredNorm().mean());
}

}  // namespace avateer::asm_core
