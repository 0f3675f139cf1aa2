// avateer/asm_core/search.h — fitting an Active Shape Model to an image: the multi-resolution
// search of Cootes, Taylor & Lanitis (1994) as stasm does it.
//
// The algorithm. Start from a shape (the mean placed in a face box, detect.h; or the previous
// frame's shape when tracking) at a coarse pyramid level l. At each level:
//   1. suggest_shape: for every landmark, sample the candidates around its current position
//      (profile.h: 2r+1 offsets along its normal in 1D, (2r+1)^2 grid offsets in 2D, level
//      pixels) and move it to the candidate whose descriptor has the least Mahalanobis cost
//      (g - mean)^T inv_covariance (g - mean) under that landmark's ProfileModel at level l;
//   2. conform_to_model: find the pose T (similarity) and shape parameters b minimising
//      sum_i w_i |T(mean + P b)_i - suggested_i|^2 (w = LandmarkInfo::weights), alternating T
//      (closed form) and b (weighted least squares in the model frame) for a few rounds, with every
//      b_k clamped to +-clamp_sigmas sqrt(lambda_k); the new shape is T(mean + P b);
//   3. repeat until converged_share of the landmarks' best candidates lay within half the search
//      range of their current position (Cootes' test), or max_iterations; then go to level l-1.
// Searched subset (SearchOptions::search_stride = k > 1, for dense models). Steps 1 and 3 then see
// only the landmarks i with i % k == 0 or i in model.ibug68 (fixed per model, evenly spread over
// the template's vertex order); step 2 gives the others weight 0, so T and b come from the
// searched landmarks alone (a weighted least squares with the factorised normal matrix
// P^T W_s P of the subset) and T(mean + P b) places the rest. With full_level0 the subset is used
// only at levels >= 1 and level 0 searches every landmark. k = 1 searches every landmark (the
// classic search, bit for bit). The cost of a level is about proportional to the landmarks
// searched; the shape model has only a few dozen modes, so a third of 1,386 landmarks still
// determines b well.
// The search runs in the face's region (profile.h): the image resampled around the start shape so
// that the face has the model's face_radius; shapes are kept in the region's level-0 pixels, scaled
// by 2^-l to sample, and mapped back to image pixels (x right, y down, 0-based) at the end.
//
// Quality. After level 0, the cost of every landmark (every searched one, with a subset at level 0)
// at its final position is averaged (the fit's mean cost c); quality = min(1, levels[0].train_cost_mean / c), in (0, 1]: 1 means the image
// around the landmarks looks as typical as the training images did at their true landmarks
// (in-sample, so held-out faces score lower even when well fitted: see the tests for typical
// values). 0 when the model does not record train_cost_mean.
//
// The regression search (version-2 models, AsmModel::cascade set). fit() and fit_from() run
// cascade.h's CascadeFitter instead of steps 1-3: the start shape (the mean placed in the box, or
// the previous shape) conformed, then every stage (fit_from: from tracking_start_stage on). The
// result's quality is the off-face test's (cascade.h: 0.5 at the trained threshold, lower off the
// face; 1 when the model has none), mean_cost its raw score, iterations one entry per stage (1 if
// it ran). fit_pyramid() is refused for such models (they have no profile pyramid).
//
//   Result<Searcher> s = Searcher::create(model);      // model must outlive the searcher
//   for (const cv::Mat& frame : video) {
//     Status ok = tracking ? s->fit_from(frame, s->result().shape) : s->fit(frame, box);
//     if (ok && s->result().quality > 0.2) use(s->result().shape);
//   }
//   Result<FitResult> r = fit(model, image, box);      // one-shot: a Searcher inside
//
// Allocation. A Searcher owns every buffer the search needs (pyramid, sampler, shapes, the
// conformer's factorised normal matrix). After the first call on an image of a given size,
// fit_pyramid() makes no heap allocation and throws nothing (tested); fit() and fit_from() add
// extract_face_region() and rebuild_pyramid(), whose OpenCV calls may allocate internal row
// buffers (the test counts them too).
//
// Failure: create() fails (kInvalid, field named) when the model's parts disagree in size (N, D,
// levels) or a level has no profiles, or an option is out of range (search_stride < 1, a subset
// too small to determine the pose and b: its normal matrix not positive definite); fit() fails (kInvalid) on an empty or unsupported image, a
// box of non-positive size, or a start shape of the wrong size or non-finite. A search that hits
// max_iterations is not a failure (converged = false).
// Thread safety: a Searcher is one thread's; the free functions are independent.
// Tests: tests/tracker/asm_search_test.cpp (unit); tests/trainer/train_*_test.cpp (trained models).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/model.h"
#include "avateer/asm_core/profile.h"
#include "avateer/data_schema/result.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::asm_core {

struct SearchOptions {
  int max_iterations = 8;        // >= 1: per level
  double converged_share = 0.9;  // 0..1: share of landmarks within half the range to stop a level
  int start_level = -1;          // fit(): first level searched; -1 = the coarsest
  int tracking_start_level = 1;  // fit_from(): first level searched (clamped to the coarsest)
  int conform_rounds = 3;        // >= 1: pose / b alternations per conform_to_model
  double clamp_sigmas = 0;       // > 0 overrides the model's ShapeModel::clamp_sigmas
  // Extract the face region again before each level after the first, around the current shape,
  // so each level sees the face at the trained size even when the box's size was off. Off by
  // default: it did not help on faces68 (11.3% vs 11.1% NME, within noise) and costs a region
  // and a pyramid per level.
  bool refit_region = false;
  // >= 1: search every k-th landmark plus those of model.ibug68, and let the shape model place the
  // rest (see the header comment); 1 = every landmark. For dense models (1,386 landmarks).
  int search_stride = 1;
  // With search_stride > 1: search every landmark at level 0 (the subset only at coarser levels).
  bool full_level0 = false;
  // Regression-cascade models (cascade.h): fit_from() runs the stages from this one (>= 0; past
  // the last: only the conform of the previous shape). fit() always runs every stage.
  int tracking_start_stage = 0;
  // Regression-cascade models: fit_from() starts from the MEAN shape at the previous shape's pose
  // (its conformed similarity, b = 0), the kind of start the cascade was trained on, so shape
  // errors do not carry from frame to frame (with the previous shape itself, a dense model trained
  // on 21 photos drifted: its head-pose residual grew 30% over 60 frames of franck.mp4). false:
  // from the previous shape conformed.
  bool tracking_from_mean = true;
};

struct FitResult {
  Eigen::MatrixX2d shape;       // N x 2, level-0 image pixels
  Eigen::VectorXd b;            // M shape parameters (clamped)
  numerics::Similarity2d pose;  // model frame -> image: shape = pose(mean + P b)
  double mean_cost = 0;         // mean over landmarks of the level-0 cost at `shape`
  double quality = 0;           // (0, 1], see the header comment
  std::vector<int> iterations;  // per level (index = level); 0 for levels not searched
  bool converged = false;       // every searched level stopped by the convergence test
};

// mean + P b as an N x 2 shape in the model frame. Requires b.size() == M.
Eigen::MatrixX2d model_shape(const ShapeModel& model, const Eigen::VectorXd& b);

// The closed-form fit of step 2 (one-shot; the Searcher uses an allocation-free copy of it).
struct Conformed {
  Eigen::MatrixX2d shape;  // N x 2: pose(mean + P b)
  Eigen::VectorXd b;       // M, clamped
  numerics::Similarity2d pose;
};
// `suggested` N x 2 in any frame; `weights` N values > 0 (empty: all 1); clamp_sigmas > 0.
// Fails (kInvalid) on a size mismatch, non-finite input, or a degenerate (zero-size) suggestion.
Result<Conformed> conform_to_model(const ShapeModel& model, const Eigen::MatrixX2d& suggested, const Eigen::VectorXd& weights = Eigen::VectorXd(),
                                   double clamp_sigmas = 3.0, int rounds = 3);

class Searcher {
 public:
  // Checks that the model's parts agree (see Failure) and sizes every buffer. The searcher keeps
  // a reference: `model` must outlive it and not change.
  static Result<Searcher> create(const AsmModel& model, const SearchOptions& options = {});

  // Searches from the mean placed in `box` (place_in_box), from options.start_level down to 0.
  Status fit(const cv::Mat& image, const FaceBox& box);
  // Searches from `previous` (N x 2, image pixels; e.g. result().shape of the last frame),
  // conformed to the model first, from options.tracking_start_level down to 0.
  Status fit_from(const cv::Mat& image, const Eigen::MatrixX2d& previous);
  // The core, on a face region's pyramid (profile.h; model.levels.size() levels) from `start`
  // (N x 2, the region's level-0 pixels) beginning at `start_level`; result() is then in the
  // region's pixels. No allocation after warm-up.
  Status fit_pyramid(const Pyramid& pyramid, const Eigen::MatrixX2d& start, int start_level);

  // The last successful fit (empty shape before the first).
  const FitResult& result() const;
  const SearchOptions& options() const;
  // The pyramid of the face region fit() and fit_from() built for the last image.
  const Pyramid& pyramid() const;

  Searcher(Searcher&&) noexcept;
  Searcher& operator=(Searcher&&) noexcept;
  ~Searcher();

 private:
  struct State;  // buffers, the conformer, the pyramid (search.cpp)
  explicit Searcher(std::unique_ptr<State> state);
  static Result<Searcher> create_cascade(const AsmModel& model, const SearchOptions& options);
  Status run_cascade(const cv::Mat& image, const Eigen::MatrixX2d& start, int first);
  Status search_region(const cv::Mat& image, const Eigen::Vector2d& centre, double radius, int start_level);
  std::unique_ptr<State> state_;
};

// One-shot fits (a Searcher inside).
Result<FitResult> fit(const AsmModel& model, const cv::Mat& image, const FaceBox& box, const SearchOptions& options = {});
Result<FitResult> fit_from(const AsmModel& model, const cv::Mat& image, const Eigen::MatrixX2d& previous, const SearchOptions& options = {});

}  // namespace avateer::asm_core
