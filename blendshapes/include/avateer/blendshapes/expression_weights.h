// avateer/blendshapes/expression_weights.h — the expression of a tracked face: the weights of the
// template's expression shapes (FACS action units) that, with the head pose held, make the template
// project onto the tracker's dense 2D landmarks. A bounded non-negative least-squares problem,
// solved every video frame; the weights, by name, drive avatars that were not built on our
// template (schema::NamedWeight in a FaceFrame).
//
// What it solves. Given N landmarks l_i (landmark i is template vertex i), a pose (R, t, s) and a
// camera, find the weights b (K shapes) minimising
//
//     sum_{i in S} | project(s R x_i(b) + t) - l_i |^2  +  ridge_px^2 sum_k b_k^2
//     subject to  0 <= b_k <= upper,
//
//     x_i(b) = base_i + sum_k b_k delta_k(i),    base = evaluate_shape(t, held weights),
//
// over the chosen vertices S, where `project` is projection.h's (pinhole or weak perspective;
// pixels, x right, y down, 0-based). The pose is NOT solved here (tracker/head_pose.h gives it).
//
// How. Gauss-Newton on the weights with the bounds kept exactly: the projection is linearised at
// the current weights (r + J db, J = d pixel / d c * s R * delta, a 2|S| x K Jacobian), the K x K
// normal equations J^T J + ridge_px^2 I are formed, and the bounded quadratic is solved exactly by
// an active-set method (Lawson-Hanson NNLS generalised to two-sided bounds, on the normal
// equations; a few K x K Cholesky solves). Relinearising repeats it (`max_iterations`, stopping
// when no weight moves by more than `tolerance`). Under a weak-perspective camera the problem is
// linear and one iteration is exact; under a pinhole the perspective divide makes it mildly
// nonlinear (a face 5 cm deep at 60 cm): each iteration cuts the error about a thousandfold, so 2
// reach 1e-5 and 3 reach 1e-9. A step that would raise the true cost is halved (at most 8 times).
// No Ceres: the problem is small (K ~ 30) and dense, and this is faster. J is formed a block of
// vertices at a time, so no 2N x K matrix is allocated.
//
// Why bounded. An action unit is off or on (default_bounds in fit_sparse.h: expression [0, 1]);
// its opposite motion is another unit, so a motion against a unit's direction gives that unit 0,
// never a negative weight. `upper` = +infinity gives plain NNLS.
//
// Accuracy (tests, default template, 0.6 m, f = 900 px). Exact landmarks give the weights back
// within 0.003 with the default ridge (to 1e-6 without it). Under 0.5 px of landmark noise the
// shapes the landmarks separate stay within 0.1, but two families of that template are nearly
// redundant in the image and trade the noise between them: the upper-lid raiser AU5 against the
// lid closers AU7 / AU43 / AU45 (up to 0.22 off), and the dimpler AU14 against AU12 / AU20 at the
// same lip corner (up to 0.15). Their sum motion is right; a larger ridge_px trades that spread
// for bias. The pose comes from elsewhere: a pose solved against the neutral while the jaw is
// open is itself biased (about 0.4 degrees for AU26 0.4), and the weights with it; alternating
// pose (against the shape of the last weights) and weights, as a tracker does frame to frame,
// converges.
//
// The basis (make_expression_basis) is everything that does not change between frames: the held
// shape and the K deltas, laid out for the solver. Build it once per template and identity (about
// 2 ms for the default template); the per-frame call then costs about 0.8 ms for 1,386 points and
// 30 shapes (Release, 2 iterations; the test prints a timing line). The convenience overload
// builds the basis on every call.
//
//   const ExpressionBasis basis = make_expression_basis(tmpl, identity_weights).value();
//   for each frame:
//     ExpressionOptions o;  o.visible = tracked.visible;  o.initial = last.values;   // warm start
//     Result<ExpressionFit> e = solve_expression_weights(basis, landmarks, head.pose, camera, o);
//     if (e) { face_frame.weights = e->named_weights();  last = *e; }
//
// Failure: every input is checked before any arithmetic, and refused with kInvalid (source
// "expression_weights", the field named): `shapes[k]` unknown, repeated, or a combination solved
// with one of its parts; `held.<name>` unknown, non-finite, or also solved; `landmarks` rows != N;
// a non-finite chosen landmark (`landmarks[12]`); `pose` non-finite, `pose.rotation` zero,
// `pose.scale` <= 0, or a chosen vertex at or behind a pinhole camera at the start (`pose`); `camera.focal_px`,
// `camera.principal_px`; `options.vertices[k]`, `options.visible`, `options.upper`,
// `options.ridge_px`, `options.max_iterations`, `options.tolerance`, `options.initial`; no chosen
// vertex (`options.vertices` / `options.visible`). A basis with K = 0 (a template without
// expression shapes) is valid: the fit returns no weights. A shape no chosen vertex sees gets 0.
//
// Thread safety: pure functions on values; concurrent calls are independent. Nothing is printed.
// A call allocates a few small buffers (P x 3, 2 x 96 x K, K x K), never throws.
// Tests: tests/blendshapes/expression_weights_test.cpp.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::face {

// The solver's fixed data for one template, one held shape and one set of solved shapes.
struct ExpressionBasis {
  std::vector<std::string> names;  // K solved shapes, in manifest order
  Weights held;                    // the held weights that shaped `base`
  Eigen::MatrixX3d base;           // N x 3, template units: evaluate_shape(t, held)
  // The K deltas, one N x K matrix per axis: dx(i, k) is delta_k(i).x (template units at weight 1;
  // a combination shape's delta is its parts' deltas, combined).
  Eigen::MatrixXd dx, dy, dz;

  int vertex_count() const { return static_cast<int>(base.rows()); }
  int shape_count() const { return static_cast<int>(names.size()); }
};

// The basis for the manifest shapes named in `shapes` (empty: every shape of group kExpression),
// on top of evaluate_shape(t, held). Fails (kInvalid) as listed in the header comment.
Result<ExpressionBasis> make_expression_basis(const FaceTemplate& t, const Weights& held = {}, const std::vector<std::string>& shapes = {});

struct ExpressionOptions {
  // Which landmarks to use: `vertices` (empty: all N), then of those the ones with visible[i]
  // (empty: all). Unused landmarks may hold any value, even NaN.
  std::vector<int> vertices;
  std::vector<bool> visible;
  double upper = 1.0;  // > 0; every weight in [0, upper]; +infinity: plain NNLS
  // Ridge prior, pixels per unit weight (>= 0; 0: off): a weight of 1 costs as much as ridge_px
  // pixels of error at one landmark. Small against the data term (a shape moving 50 landmarks by
  // 10 px has |J_k|^2 = 5,000 px^2; ridge 1 px biases it by 1 / 5,000), it settles shapes the
  // landmarks barely see and trades near-duplicate shapes (AU43 vs AU45_L + AU45_R) evenly.
  double ridge_px = 1.0;
  int max_iterations = 5;  // >= 1: Gauss-Newton relinearisations (pinhole; weak perspective needs 1)
  // > 0: stop when no weight moved by more than this in the last iteration. Each iteration shrinks
  // the error about a thousandfold for a face at 0.6 m (measured), so the default leaves the
  // weights within about 1e-5 of the converged ones, usually after 2 iterations.
  double tolerance = 1e-2;
  // Warm start, in basis order (empty: all 0; else K finite values, clamped into the bounds). It
  // changes the number of active-set steps, not the answer (the problem is convex per iteration).
  Eigen::VectorXd initial;
};

struct ExpressionFit {
  std::vector<std::string> names;  // K, the basis's
  Eigen::VectorXd values;          // K weights in [0, upper], basis order
  Weights weights;                 // name -> value of the K solved shapes (not the held ones)
  double initial_rms_px = 0;       // sqrt(mean |project - l|^2) over the used points at the start
  double rms_px = 0;               // the same at the solution
  int points = 0;                  // landmarks used
  int iterations = 0;              // Gauss-Newton iterations run
  int active_set_steps = 0;        // bound changes over all iterations (for profiling)

  // The weights as FaceFrame entries (float), in basis order.
  std::vector<schema::NamedWeight> named_weights() const;
};

// Solves the expression weights for one frame (header comment). `pose` maps template to camera
// space (c = s R p + t), as head_pose.h and fit_sparse.h give it.
Result<ExpressionFit> solve_expression_weights(const ExpressionBasis& basis, const Eigen::MatrixX2d& landmarks, const schema::Pose& pose,
                                               const schema::Camera& camera, const ExpressionOptions& options = {});

// make_expression_basis(t, held) (every kExpression shape), then the solve: for one-off calls.
Result<ExpressionFit> solve_expression_weights(const FaceTemplate& t, const Weights& held, const Eigen::MatrixX2d& landmarks,
                                               const schema::Pose& pose, const schema::Camera& camera, const ExpressionOptions& options = {});

}  // namespace avateer::face
