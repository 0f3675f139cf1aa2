// avateer/trainer/shape_model.h — the point distribution model (Cootes et al. 1995, Sec. 3-4):
// weighted generalised Procrustes analysis, then principal components.
//
// 1. Align: procrustes.h's align_shapes with the landmark weights (ProcrustesOptions::weights)
//    gives the mean's frame (centred, unit RMS radius, upright); with non-uniform weights every
//    shape is aligned by the weighted similarity (sum_i w_i |T x_i - mean_i|^2).
// 2. Tangent space: each aligned shape x is scaled by (mean . mean) / (x . mean), so that the
//    variation is linear about the mean.
// 3. PCA of the 2N-vectors (x0, y0, x1, y1, ...): the eigenvectors of their covariance (computed
//    through the smaller of the S x S Gram matrix and the 2N x 2N covariance, S shapes), in order of
//    eigenvalue, keeping the fewest modes whose eigenvalues sum to variance_share of the total
//    (and at most max_modes when > 0). Each eigenvector's largest-magnitude entry is made positive
//    so the model is unique.
//
//   Result<asm_core::ShapeModel> m = train_shape_model(shapes, weights, {});
//   // m->mean (2N, model frame), m->eigenvectors (2N x M), m->eigenvalues (M)
//
// Cost: O(S N) per Procrustes iteration, O(S N min(S, 2N)) + O(min(S, 2N)^3) for the PCA.
// Failure (kInvalid, field named): fewer than 2 shapes, shapes of different sizes, a non-finite or
// degenerate shape, weights of the wrong size or not > 0, options out of range.
// Thread safety: pure function. Tests: tests/trainer/train_shape_model_test.cpp.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"
#include "avateer/trainer/procrustes.h"

namespace avateer::trainer {

struct ShapeModelOptions {
  double variance_share = 0.98;  // (0, 1]
  int max_modes = 0;             // > 0 caps M
  double clamp_sigmas = 3.0;     // > 0: stored in the model (b_k within +-clamp_sigmas sqrt(lambda_k))
  ProcrustesOptions procrustes;
};

// `shapes`: S shapes, N x 2 each (any frame, e.g. image pixels). `weights`: empty (all 1) or N > 0.
Result<asm_core::ShapeModel> train_shape_model(const std::vector<Eigen::MatrixX2d>& shapes, const Eigen::VectorXd& weights,
                                               const ShapeModelOptions& options = {});

}  // namespace avateer::trainer
