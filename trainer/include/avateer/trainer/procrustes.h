// avateer/trainer/procrustes.h — generalised Procrustes analysis (Cootes et al. 1995, Sec. 3.1).
//
// Aligns a set of shapes (each N x 2, landmark i in row i) to their common mean by similarity
// transforms, iterating: align every shape to the current mean, re-estimate the mean, normalise
// the mean (centroid at the origin, unit RMS radius, and a fixed orientation so the result does
// not drift), until the mean moves less than `tolerance`. The fixed orientation is that of the
// average of the centred, unit-size but unrotated input shapes: upright faces give an upright mean.
//
//   Result<ProcrustesResult> g = align_shapes(shapes);
//   g->mean;       // N x 2, centred, RMS radius 1
//   g->aligned[k]; // shape k in the mean's frame
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/numerics/similarity_2d.h"

namespace avateer::trainer {

struct ProcrustesOptions {
  int max_iterations = 100;
  double tolerance = 1e-10;  // RMS change of the normalised mean between iterations
  // Per-landmark weights of the alignments: empty (or all equal) for plain GPA; otherwise N
  // values > 0, and the plain GPA's result is refined by the same iteration with every shape
  // aligned to the mean by weighted least squares, the mean keeping the plain result's orientation.
  Eigen::VectorXd weights;
};

struct ProcrustesResult {
  Eigen::MatrixX2d mean;                        // N x 2, centroid 0, RMS distance to it 1
  std::vector<Eigen::MatrixX2d> aligned;        // each shape mapped into the mean's frame
  std::vector<numerics::Similarity2d> to_mean;  // aligned[k] = to_mean[k].apply(shapes[k])
  int iterations = 0;
  double rms_residual = 0;  // RMS over shapes and points of |aligned - mean|
};

// Fails (kInvalid) on fewer than 2 shapes, shapes of different sizes, a degenerate shape, or
// weights of the wrong size or not all > 0.
Result<ProcrustesResult> align_shapes(const std::vector<Eigen::MatrixX2d>& shapes, const ProcrustesOptions& options = {});

}  // namespace avateer::trainer
