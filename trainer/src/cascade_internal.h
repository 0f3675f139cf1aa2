// Private pieces of the cascade training (cascade_training.h): the starts, the ridge regression and
// a small parallel loop.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"
#include "avateer/numerics/similarity_2d.h"
#include "avateer/trainer/cascade_training.h"

namespace avateer::trainer::detail {

// A portable random stream (splitmix64): the same numbers on every platform and standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();  // [0, 1)
  double normal();   // N(0, 1), Box-Muller
 private:
  std::uint64_t state_;
};

// The seed of item `index`'s own stream.
std::uint64_t item_seed(std::uint64_t seed, std::uint64_t index);

// One start of the training: which sample, the shape it starts from (image pixels), and the state
// it has reached (pose, b).
struct Start {
  int sample = 0;
  Eigen::MatrixX2d shape;                            // the start shape, image pixels
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // its centroid and RMS radius: the ROI
  double radius = 1;
  numerics::Similarity2d pose;
  Eigen::VectorXd b;
};

// A detector's error on one face: ground-truth box centre minus detector box centre, in detector
// box widths, and log(truth box width / detector box width).
struct BoxError {
  double dx = 0, dy = 0, log_scale = 0;
};

// The errors of the matched boxes (boxes[i] of samples[i]).
std::vector<BoxError> box_errors(const std::vector<Eigen::MatrixX2d>& truths, const std::vector<std::optional<asm_core::FaceBox>>& boxes,
                                 const asm_core::BoxPlacement& placement);

// Step 1 of cascade_training.h: options.starts starts per sample (sample-major order).
std::vector<Start> make_starts(const std::vector<Eigen::MatrixX2d>& truths, const std::vector<std::optional<asm_core::FaceBox>>& boxes,
                               const asm_core::AsmModel& model, const CascadeTrainOptions& options);

// The mean of `model` placed in `box`, turned by `angle` radians about the box centre.
Eigen::MatrixX2d placed_start(const asm_core::AsmModel& model, const asm_core::FaceBox& box, double angle);

// Calls fn(begin, end, thread) over [0, n) split into `threads` contiguous ranges, in parallel.
void parallel_ranges(int n, int threads, const std::function<void(int begin, int end, int thread)>& fn);

// The ridge regression of step 2: X is F x S (one descriptor per column), Y is U x S, weights
// empty or S values >= 0. Returns the (F + 1) x U map (bias in the last row) minimising
// sum_j w_j |y_j - W^T [x_j; 1]|^2 + lambda |W_x|^2, lambda = ridge trace(G_c) / F. Fails
// (kInvalid) when the system is not positive definite.
Result<Eigen::MatrixXd> ridge_regression(const Eigen::MatrixXf& x, const Eigen::MatrixXf& y, const Eigen::VectorXd& weights, double ridge,
                                         int threads);

// The NME (percent, outer eye corners) of a shape's 68 points against the truth's; ibug68 maps them.
double nme68(const Eigen::MatrixX2d& shape, const Eigen::MatrixX2d& truth, const std::vector<int>& ibug68);

// Step 3 of cascade_training.h: the off-face test's weights and threshold, into `cascade`. The
// starts are at the end of the cascade; last_stage_x holds the descriptors each read at the last
// stage (F x starts).
Status train_quality(const std::vector<cv::Mat>& greys, const std::vector<Eigen::MatrixX2d>& truths, const std::vector<Start>& starts,
                     const Eigen::MatrixXf& last_stage_x, const asm_core::AsmModel& model, asm_core::RegressionCascade& cascade,
                     const CascadeTrainOptions& options, const std::function<void(int done, int total)>& progress);

}  // namespace avateer::trainer::detail
