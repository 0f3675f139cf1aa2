// The 2D similarity and its least-squares fit (similarity_2d.h).
#include "avateer/numerics/similarity_2d.h"

#include <cmath>
#include <optional>
#include <string>

namespace avateer::numerics {
namespace {

// A spread below this fraction of the coordinates' magnitude is rounding noise (the mean of equal
// values is not exactly that value), not a shape.
constexpr double kMinRelativeSpread = 1e-9;

// The closed form's last step, shared by both layouts: the weighted centroids (fx, fy) of `from`
// and (tx, ty) of `to`, and the centred sums S = sum w |p|^2, dot = sum w p.q, cross = sum w p x q.
struct Sums {
  double fx = 0, fy = 0, tx = 0, ty = 0;
  double sxx = 0, dot = 0, cross = 0;
};

// a = dot / S, b = cross / S, t = (tx, ty) - [a -b; b a] (fx, fy). nullopt when S is not above
// 1e-300 (the points of `from` coincide) or, with `need_scale`, the result is not finite or its
// scale is not above 1e-12.
std::optional<Similarity2d> from_sums(const Sums& m, bool need_scale) {
  if (!(m.sxx > 1e-300)) return std::nullopt;
  Similarity2d s;
  s.a = m.dot / m.sxx;
  s.b = m.cross / m.sxx;
  if (need_scale && (!(s.scale() > 1e-12) || !std::isfinite(s.a) || !std::isfinite(s.b))) return std::nullopt;
  s.t = Eigen::Vector2d(m.tx - (s.a * m.fx - s.b * m.fy), m.ty - (s.b * m.fx + s.a * m.fy));
  return s;
}

// The sums of N x 2 point sets: the centroids as Eigen's weighted means, then one pass.
Sums matrix_sums(const Eigen::MatrixX2d& from, const Eigen::MatrixX2d& to, const Eigen::VectorXd& w) {
  const double wsum = w.sum();
  const Eigen::RowVector2d cf = (w.transpose() * from) / wsum;
  const Eigen::RowVector2d ct = (w.transpose() * to) / wsum;
  const Eigen::MatrixX2d x = from.rowwise() - cf;
  const Eigen::MatrixX2d y = to.rowwise() - ct;
  Sums m{cf.x(), cf.y(), ct.x(), ct.y()};
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    m.sxx += w[i] * x.row(i).squaredNorm();
    m.dot += w[i] * (x(i, 0) * y(i, 0) + x(i, 1) * y(i, 1));
    m.cross += w[i] * (x(i, 0) * y(i, 1) - x(i, 1) * y(i, 0));
  }
  return m;
}

// The sums of interleaved point sets (x0 y0 x1 y1 ...), allocating nothing: two passes of scalar
// sums. nullopt when the weights do not sum above 0.
std::optional<Sums> interleaved_sums(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const Eigen::VectorXd& w) {
  Sums m;
  double sw = 0;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    sw += w[i];
    m.fx += w[i] * from[2 * i];
    m.fy += w[i] * from[2 * i + 1];
    m.tx += w[i] * to[2 * i];
    m.ty += w[i] * to[2 * i + 1];
  }
  if (!(sw > 0)) return std::nullopt;
  m.fx /= sw, m.fy /= sw, m.tx /= sw, m.ty /= sw;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double ax = from[2 * i] - m.fx, ay = from[2 * i + 1] - m.fy;
    const double bx = to[2 * i] - m.tx, by = to[2 * i + 1] - m.ty;
    m.sxx += w[i] * (ax * ax + ay * ay);
    m.dot += w[i] * (ax * bx + ay * by);
    m.cross += w[i] * (ax * by - ay * bx);
  }
  return m;
}

}  // namespace

double Similarity2d::scale() const { return std::hypot(a, b); }
double Similarity2d::angle() const { return std::atan2(b, a); }

Eigen::Matrix2d Similarity2d::linear() const {
  Eigen::Matrix2d m;
  m << a, -b, b, a;
  return m;
}

Eigen::MatrixX2d Similarity2d::apply(const Eigen::MatrixX2d& points) const { return (points * linear().transpose()).rowwise() + t.transpose(); }

Similarity2d Similarity2d::inverse() const {
  const double s2 = a * a + b * b;
  Similarity2d inv;
  inv.a = a / s2;
  inv.b = -b / s2;
  inv.t = -(inv.linear() * t);
  return inv;
}

Similarity2d Similarity2d::operator*(const Similarity2d& o) const {
  Similarity2d r;
  r.a = a * o.a - b * o.b;
  r.b = a * o.b + b * o.a;
  r.t = linear() * o.t + t;
  return r;
}

Result<Similarity2d> fit_similarity_2d(const Eigen::MatrixX2d& from, const Eigen::MatrixX2d& to, const Eigen::VectorXd& weights) {
  auto invalid = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "fit_similarity_2d", field, what); };
  const Eigen::Index n = from.rows();
  if (to.rows() != n) return invalid("to", "expected " + std::to_string(n) + " points (as many as `from`), found " + std::to_string(to.rows()));
  if (n < 2) return invalid("from", "expected at least 2 points, found " + std::to_string(n));
  if (!from.allFinite()) return invalid("from", "not finite");
  if (!to.allFinite()) return invalid("to", "not finite");
  if (weights.size() != 0 && weights.size() != n)
    return invalid("weights", "expected 0 or " + std::to_string(n) + " weights, found " + std::to_string(weights.size()));
  const Eigen::VectorXd w = weights.size() == 0 ? Eigen::VectorXd::Ones(n) : weights;
  if (!w.allFinite() || (w.array() < 0).any()) return invalid("weights", "expected finite values >= 0");
  if (!(w.sum() > 0)) return invalid("weights", "expected a positive sum");
  const Sums m = matrix_sums(from, to, w);
  const std::optional<Similarity2d> s = from_sums(m, false);
  if (!s || !(std::sqrt(m.sxx / w.sum()) > kMinRelativeSpread * from.cwiseAbs().maxCoeff()))
    return invalid("from", "the points have no (weighted) spread: they all coincide");
  return *s;
}

bool fit_similarity_2d_interleaved(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const Eigen::VectorXd& weights, Similarity2d& out) {
  const std::optional<Sums> m = interleaved_sums(from, to, weights);
  const std::optional<Similarity2d> s = m ? from_sums(*m, true) : std::nullopt;
  if (s) out = *s;
  return s.has_value();
}

double rms_distance(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& b) {
  if (a.rows() == 0) return 0;
  return std::sqrt((a - b).rowwise().squaredNorm().mean());
}

}  // namespace avateer::numerics
