// Private: the allocation-free conform step shared by conform_to_model() and the Searcher.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "avateer/asm_core/model.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::asm_core::detail {

struct ConformInputs {
  const ShapeModel* model;
  const Eigen::VectorXd* weights;          // N, > 0
  const Eigen::VectorXd* limit;            // M: clamp_sigmas sqrt(lambda)
  const Eigen::LLT<Eigen::MatrixXd>* llt;  // of P^T W P (unused when uniform)
  bool uniform;                            // all weights equal: P^T W P = w I
};

struct ConformBuffers {  // all 2N except rhs and b (M)
  Eigen::VectorXd model_xy, local, residual, xy, rhs, b;
  numerics::Similarity2d pose;
};

// s applied to N points interleaved (x0 y0 x1 y1 ...; the layout of numerics::fit_similarity_2d_interleaved).
void apply_similarity(const numerics::Similarity2d& s, const Eigen::VectorXd& in, Eigen::VectorXd& out);

// Alternates pose and b `rounds` times starting from io.b; writes io.pose, io.b, io.xy. False
// (and io.pose left at its last good value) when the suggestion is degenerate.
bool conform(const ConformInputs& in, const Eigen::VectorXd& suggested, int rounds, ConformBuffers& io);

void prepare(const ShapeModel& model, const Eigen::VectorXd& weights, double clamp_sigmas, Eigen::VectorXd& limit, Eigen::LLT<Eigen::MatrixXd>& llt,
             bool& uniform);
void resize_buffers(Eigen::Index n, Eigen::Index m, ConformBuffers& io);

}  // namespace avateer::asm_core::detail
