// avateer/numerics/similarity_2d.h — 2D similarity transforms, and the least-squares fit of one
// between two point sets.
//
// A similarity maps a point p to  s R(theta) p + t,  written here as
//     [a -b] p + t,   a = s cos(theta), b = s sin(theta)     (no reflection).
//     [b  a]
// Point sets are N x 2 matrices, row i the point i, in any one frame (pixels, normalised model
// units, template units); theta is counter-clockwise in that frame's own axes (clockwise on screen
// for image pixels, whose y points down).
//
// The fit: the similarity minimising  sum_i w_i |T(from_i) - to_i|^2,  in closed form: with the
// weighted centroids f, g and the centred points p_i = from_i - f, q_i = to_i - g,
//     a = sum w_i p_i . q_i / S,   b = sum w_i (p_i x q_i) / S,   S = sum w_i |p_i|^2,
//     t = g - [a -b; b a] f.
// Its users: the Active Shape Model's Procrustes alignment and "conform to the model" step
// (Cootes et al. 1995, Appendix B), step 2 of the paper's Algorithm 2 (blendshapes'
// reconstruct_face.h), and the tracker's head-stabilised landmark filter.
//
//   Result<Similarity2d> t = fit_similarity_2d(model_shape, image_shape);   // least squares
//   Eigen::MatrixX2d placed = t->apply(model_shape);
//
// Thread safety: value types and pure functions. Nothing is printed.
// Tests: tests/numerics/similarity_2d_test.cpp.
#pragma once

#include <Eigen/Core>

#include "avateer/data_schema/result.h"

namespace avateer::numerics {

struct Similarity2d {
  double a = 1, b = 0;  // s cos(theta), s sin(theta)
  Eigen::Vector2d t = Eigen::Vector2d::Zero();

  double scale() const;                                          // s = sqrt(a^2 + b^2)
  double angle() const;                                          // theta, radians
  Eigen::Matrix2d linear() const;                                // [a -b; b a]
  Eigen::MatrixX2d apply(const Eigen::MatrixX2d& points) const;  // N x 2 -> N x 2
  Similarity2d inverse() const;                                  // requires scale() > 0
  Similarity2d operator*(const Similarity2d& other) const;       // (this * other)(p) = this(other(p))
  bool operator==(const Similarity2d& o) const { return a == o.a && b == o.b && t == o.t; }
};

// The least-squares similarity from `from` to `to`. `weights` is empty (all ones) or N values
// >= 0 with a positive sum. Fails (kInvalid, naming "from", "to" or "weights") when the sizes
// differ, there are fewer than 2 points, a value is not finite, or `from` has no (weighted) spread
// beyond rounding (its RMS radius at most 1e-9 of its largest coordinate).
Result<Similarity2d> fit_similarity_2d(const Eigen::MatrixX2d& from, const Eigen::MatrixX2d& to, const Eigen::VectorXd& weights = Eigen::VectorXd());

// The same fit for inner loops (the same closed form; its sums run in another order, so the two
// agree to rounding, not to the bit), allocating nothing and checking nothing beyond it:
// `from` and `to` hold N points interleaved (x0 y0 x1 y1 ..., 2N values) and `weights` N values.
// Returns false, leaving `out` alone, when the weights sum to zero, the weighted points coincide,
// or the result is not finite or has a scale below 1e-12.
bool fit_similarity_2d_interleaved(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const Eigen::VectorXd& weights, Similarity2d& out);

// The root-mean-square distance between corresponding points (0 for no points).
double rms_distance(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& b);

}  // namespace avateer::numerics
