// The 2D similarity and its least-squares fit (similarity_2d.h).
#include "avateer/numerics/similarity_2d.h"

#include <cmath>
#include <string>

namespace avateer::numerics {
namespace {

// A spread below this fraction of the coordinates' magnitude is rounding noise (the mean of equal
// values is not exactly that value), not a shape.
constexpr double kMinRelativeSpread = 1e-9;

struct ClosedForm {
  Similarity2d s;
  double mean_square_radius = 0;  // S / sum w: the weighted spread of `from`
  bool ok = false;
};

// The header's closed form over N points read through x(i), y(i) of `from` and `to`: one pass
// for the weighted centroids, one for S, the dot and the cross sums.
template <class From, class To, class Weights>
ClosedForm closed_form(Eigen::Index n, const From& from, const To& to, const Weights& w) {
  ClosedForm r;
  double sw = 0, fx = 0, fy = 0, tx = 0, ty = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    sw += w(i);
    fx += w(i) * from(i, 0);
    fy += w(i) * from(i, 1);
    tx += w(i) * to(i, 0);
    ty += w(i) * to(i, 1);
  }
  if (!(sw > 0)) return r;
  fx /= sw, fy /= sw, tx /= sw, ty /= sw;
  double sxx = 0, dot = 0, cross = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ax = from(i, 0) - fx, ay = from(i, 1) - fy;
    const double bx = to(i, 0) - tx, by = to(i, 1) - ty;
    sxx += w(i) * (ax * ax + ay * ay);
    dot += w(i) * (ax * bx + ay * by);
    cross += w(i) * (ax * by - ay * bx);
  }
  if (!(sxx > 1e-300)) return r;
  r.s.a = dot / sxx;
  r.s.b = cross / sxx;
  if (!(r.s.scale() > 1e-12) || !std::isfinite(r.s.a) || !std::isfinite(r.s.b)) return r;
  r.s.t = Eigen::Vector2d(tx - (r.s.a * fx - r.s.b * fy), ty - (r.s.b * fx + r.s.a * fy));
  r.mean_square_radius = sxx / sw;
  r.ok = true;
  return r;
}

// An interleaved vector (x0 y0 x1 y1 ...) read as points.
struct Interleaved {
  const Eigen::VectorXd& v;
  double operator()(Eigen::Index i, int axis) const { return v[2 * i + axis]; }
};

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
  if (!weights.allFinite() || (weights.array() < 0).any()) return invalid("weights", "expected finite values >= 0");
  if (weights.size() != 0 && !(weights.sum() > 0)) return invalid("weights", "expected a positive sum");
  const ClosedForm r = weights.size() == 0 ? closed_form(n, from, to, [](Eigen::Index) { return 1.0; }) : closed_form(n, from, to, weights);
  if (!r.ok || !(std::sqrt(r.mean_square_radius) > kMinRelativeSpread * from.cwiseAbs().maxCoeff()))
    return invalid("from", "the points have no (weighted) spread: they all coincide");
  return r.s;
}

bool fit_similarity_2d_interleaved(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const Eigen::VectorXd& weights, Similarity2d& out) {
  const ClosedForm r = closed_form(weights.size(), Interleaved{from}, Interleaved{to}, weights);
  if (r.ok) out = r.s;
  return r.ok;
}

double rms_distance(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& b) {
  if (a.rows() == 0) return 0;
  return std::sqrt((a - b).rowwise().squaredNorm().mean());
}

}  // namespace avateer::numerics
