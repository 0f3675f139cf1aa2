#include "avateer/trainer/procrustes.h"

#include <cmath>
#include <string>

namespace avateer::trainer {
namespace {

// Centroid at the origin and unit RMS radius.
Eigen::MatrixX2d normalised(const Eigen::MatrixX2d& s) {
  Eigen::MatrixX2d c = s.rowwise() - s.colwise().mean();
  const double r = std::sqrt(c.rowwise().squaredNorm().mean());
  return c / r;
}

// The GPA iteration from r.mean: align every shape to the mean (weighted least squares when
// `weights` is set), average, normalise, turn the average back to `reference`'s orientation;
// until the mean moves less than the tolerance. Then the final alignments and the residual.
Status iterate(const std::vector<Eigen::MatrixX2d>& shapes, const Eigen::VectorXd& weights, const Eigen::MatrixX2d& reference,
               const ProcrustesOptions& options, ProcrustesResult& r) {
  const Eigen::Index n = shapes[0].rows();
  for (int it = 1; it <= options.max_iterations; ++it) {
    r.iterations = it;
    Eigen::MatrixX2d next = Eigen::MatrixX2d::Zero(n, 2);
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      auto t = numerics::fit_similarity_2d(shapes[k], r.mean, weights);
      if (!t) return t.error().with_source("align_shapes: shapes[" + std::to_string(k) + "]");
      next += t->apply(shapes[k]);
    }
    next = normalised(next / static_cast<double>(shapes.size()));
    // Keep the reference's orientation so the mean cannot rotate from one iteration to the next.
    auto back = numerics::fit_similarity_2d(next, reference);
    if (!back) return back.error();
    numerics::Similarity2d rot = *back;
    const double s = rot.scale();
    rot.a /= s;
    rot.b /= s;
    rot.t.setZero();
    next = rot.apply(next);
    const double change = numerics::rms_distance(next, r.mean);
    r.mean = next;
    if (change < options.tolerance) break;
  }
  double sum = 0;
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    r.to_mean[k] = numerics::fit_similarity_2d(shapes[k], r.mean, weights).value();
    r.aligned[k] = r.to_mean[k].apply(shapes[k]);
    sum += (r.aligned[k] - r.mean).rowwise().squaredNorm().sum();
  }
  r.rms_residual = std::sqrt(sum / (static_cast<double>(shapes.size()) * static_cast<double>(n)));
  return Ok{};
}

}  // namespace

Result<ProcrustesResult> align_shapes(const std::vector<Eigen::MatrixX2d>& shapes, const ProcrustesOptions& options) {
  if (shapes.size() < 2)
    return Error(ErrorKind::kInvalid, "align_shapes", "shapes", "needs at least 2 shapes, found " + std::to_string(shapes.size()));
  const Eigen::Index n = shapes[0].rows();
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    if (shapes[k].rows() != n) {
      return Error(ErrorKind::kInvalid, "align_shapes", "shapes[" + std::to_string(k) + "]",
                   "has " + std::to_string(shapes[k].rows()) + " points, shape 0 has " + std::to_string(n));
    }
  }
  const Eigen::VectorXd& w = options.weights;
  if (w.size() != 0 && w.size() != n) {
    return Error(ErrorKind::kInvalid, "align_shapes", "options.weights",
                 "expected " + std::to_string(n) + " values, found " + std::to_string(w.size()));
  }
  if (w.size() != 0 && (!w.allFinite() || !(w.array() > 0).all()))
    return Error(ErrorKind::kInvalid, "align_shapes", "options.weights", "expected finite values > 0");
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const Eigen::MatrixX2d c = shapes[k].rowwise() - shapes[k].colwise().mean();
    if (!shapes[k].allFinite() || !(c.rowwise().squaredNorm().sum() > 1e-300)) {
      return Error(ErrorKind::kInvalid, "align_shapes", "shapes[" + std::to_string(k) + "]", "non-finite, or all points coincide");
    }
  }
  // The orientation of the result: that of the average of the centred, scaled but unrotated
  // shapes, so that a set of upright faces gives an upright mean.
  Eigen::MatrixX2d reference = Eigen::MatrixX2d::Zero(n, 2);
  for (const auto& s : shapes) reference += normalised(s);
  reference = normalised(reference);
  ProcrustesResult r;
  r.mean = reference;
  r.aligned.resize(shapes.size());
  r.to_mean.resize(shapes.size());
  if (Status s = iterate(shapes, Eigen::VectorXd(), reference, options, r); !s) return s.error();
  if (w.size() == 0 || (w.array() == w[0]).all()) return r;
  // The weighted refinement, from the plain result and keeping its orientation.
  const Eigen::MatrixX2d plain = r.mean;
  if (Status s = iterate(shapes, w, plain, options, r); !s) return s.error();
  return r;
}

}  // namespace avateer::trainer
