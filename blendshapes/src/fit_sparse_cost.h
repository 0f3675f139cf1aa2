// Private to fit_sparse.cpp (and its unit test): the fit's point residuals with their analytic
// derivatives. The formula is fit_model::project_point's (fit_sparse.h), i.e. projection.h's:
//
//     r_j = sqrt(weight_j) * (project(s R(aa) x_j + t; focal) - observed_j),   x_j = base_j + D_j w,
//
// evaluated for a run of points at once, so that the rotation and its derivative are computed once
// per evaluation, not once per point, and the weights' Jacobian is the chain rule through the
// vertex, (dr/dx) D_j, whatever the number of shapes K.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/data_schema/pose.h"

namespace avateer::face::fit_cost {

// The observed points with their vertices' data, restricted to what the fit reads.
struct Points {
  Eigen::Matrix3Xd base;        // 3 x P: each point's vertex in the held shape (template units)
  Eigen::MatrixXd deltas;       // 3P x K: rows 3j..3j+2 are point j's vertex delta per solved shape
  Eigen::Matrix2Xd observed;    // 2 x P pixels, x right, y down
  Eigen::VectorXd sqrt_weight;  // P
  schema::Camera camera;        // model and principal point (the focal is a parameter)

  Eigen::Index size() const { return base.cols(); }
  Eigen::Index shapes() const { return deltas.cols(); }
};

// Residuals (2 per point, x then y) of points first .. first + count - 1, and, when `jacobians` is
// not null, the derivatives for each non-null entry, row-major (2 count) x block size:
//   params[0] rotation, angle-axis (3)     params[1] translation (3)
//   params[2] scale (1)                    params[3] focal, pixels (1)
//   params[4] weights (K), only when K > 0
void evaluate(const Points& points, Eigen::Index first, Eigen::Index count, double const* const* params, double* residuals, double** jacobians);

}  // namespace avateer::face::fit_cost
