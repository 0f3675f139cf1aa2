// avateer/asm_core/similarity.h — 2D similarity transforms between landmark shapes.
//
// The Active Shape Model aligns shapes to one another throughout: Procrustes analysis in training,
// and "conform to the model" in every search iteration (Cootes et al. 1995, Appendix B). A
// similarity transform maps a point p to  s R(theta) p + t,  written here as
//     [a -b] p + t,   a = s cos(theta), b = s sin(theta).
//     [b  a]
// Shapes are N x 2 matrices of points in one frame (pixels, or normalised model units); row i is
// landmark i.
//
//   Similarity t = align_similarity(model_shape, image_shape);      // least squares
//   Eigen::MatrixX2d placed = t.apply(model_shape);
//
// Thread safety: value types and pure functions.
#pragma once

#include <Eigen/Core>

#include "avateer/data_schema/result.h"

namespace avateer::asm_core {

struct Similarity {
  double a = 1, b = 0;  // s cos(theta), s sin(theta)
  Eigen::Vector2d t = Eigen::Vector2d::Zero();

  double scale() const;            // s = sqrt(a^2 + b^2)
  double angle() const;            // theta, radians, counter-clockwise in the shape's axes
  Eigen::Matrix2d linear() const;  // [a -b; b a]
  Eigen::MatrixX2d apply(const Eigen::MatrixX2d& shape) const;
  Similarity inverse() const;  // requires scale() > 0
  // (this * other)(p) = this(other(p)).
  Similarity operator*(const Similarity& other) const;
};

// The similarity minimising sum_i w_i |T(from_i) - to_i|^2 (closed form). `weights` is empty
// (all ones) or N non-negative values. Fails (kInvalid) when the shapes differ in size, have fewer
// than 2 points, contain non-finite values, or `from` has (weighted) zero spread.
Result<Similarity> align_similarity(const Eigen::MatrixX2d& from, const Eigen::MatrixX2d& to, const Eigen::VectorXd& weights = Eigen::VectorXd());

// Root-mean-square distance between corresponding points.
double rms_distance(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& b);

}  // namespace avateer::asm_core
