// avateer/blendshapes/fit_annotation.h — a dense annotation of a face from its sparse points: the
// template fitted to them (fit_sparse.h), then, optionally, warped so that the points' own
// vertices land exactly on them. The annotator's auto-fit and the trainer's densification of
// 68-point ground truth both use it.
//
// Steps:
//   1. The camera: a pinhole of focal max(W, H) px with the principal point at the image centre
//      ((W - 1) / 2, (H - 1) / 2), unless options.camera is given.
//   2. fit_sparse in two stages, the second starting where the first ended: the pose alone (the
//      closed-form start, then Levenberg-Marquardt); then the pose with the expression AND the
//      anthropometric shapes together. Which of the two explains a point is decided by their
//      priors, not by an order: each group has its own Gaussian prior at 0, its strength relative
//      to the face's size in the image, face_px = the RMS distance of the points from their
//      centroid (pixels): strength_px = identity_prior * face_px for the anthropometric shapes,
//      expression_prior * face_px for the expressions. So a weight change of 1 costs as much as
//      moving one point by that many face sizes, and the same face gives the same weights at any
//      resolution. Weights that the points push against a bound are held there
//      (FitOptions::hold_bound_weights), so a warm start converges in a few iterations; both
//      stages stop at a relative cost change of function_tolerance. Every default bound holds
//      (fit_sparse.h: expressions [0, 1], anthropometric [-1, 1]).
//      The defaults were chosen on real faces (bench/template_fit_bench.cpp): on the 1,166
//      faces68-large photos a fit and the fit of the mirrored photo agree (pitch, -yaw, -roll,
//      identity weights) to rounding; over 11 frames of one person (franck, dlib's points) each
//      identity weight's standard deviation is under 0.07; under 1% of the weights end at a bound
//      other than an expression's 0. The price is the residual: 8.56 px RMS mean there, against
//      7.22 px for weak priors (1 px per unit weight) that let a third of the weights run to
//      their bounds, which reads the person's identity, and the points' noise, as expression and
//      pose. The priors shrink what the points show weakly: on a synthetic face with 1.5 px of
//      noise a face_width of 0.4 comes out 0.08 (tests/blendshapes/fit_annotation_test.cpp).
//   3. Exact landing (options.land_points): the residual r_j = q_j - projected_j of each point
//      is spread over the face by a 2D thin-plate spline in the image (interpolating: r_j exactly at
//      projected_j, smooth in between, affine far away), evaluated at every vertex's projection,
//      faded beyond the points by exp(-(d / (falloff * D))^2) (d: the distance to the nearest
//      point, D: the diagonal of the points' box; 1 at every point, so they still land exactly),
//      and turned into a per-vertex offset in template space that moves the vertex by exactly that
//      many pixels at its own depth: delta = R^T (du d / f, -dv d / f, 0) / s, d the vertex's depth
//      (pinhole; weak perspective: d = 1). Offsets are what a human's drags make, so they survive
//      a change of pose or weights in the annotator.
//   4. The landmarks are the posed vertices (posing.h: visibility from the backface and depth
//      tests), origin kAutoFit.
//
//   auto f = fit_annotation(tmpl, ibug68_points(tmpl, pts68).value(), image.cols, image.rows);
//   if (f) annotation.faces.push_back(f->face);     // f->fit_rms_px: before the landing
//
// Thread safety: pure. Nothing is printed.
#pragma once

#include <optional>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/result.h"

namespace avateer::face {

struct FitAnnotationOptions {
  std::optional<schema::Camera> camera;  // default: step 1
  bool expressions = true;               // stage 2 solves the expression shapes
  bool anthropometric = true;            // stage 2 solves the anthropometric shapes
  bool land_points = true;               // step 3
  // Prior strengths of stage 2 (>= 0), in face sizes per unit weight (step 2): a Gaussian prior of
  // standard deviation sigma_pt / (prior * face_px) on each weight when the points' error has
  // standard deviation sigma_pt. 0 switches a group's prior off.
  double identity_prior = 0.4;    // anthropometric shapes
  double expression_prior = 0.2;  // expression shapes
  // Thin-plate spline regularisation (px^2): 0 interpolates exactly; larger values smooth.
  double spline_smoothing = 0.0;
  // Where the landing fades out, as a fraction of the points' box diagonal (> 0).
  double falloff = 0.15;
  // Warm start (a tracker's next frame): step 2 starts at initial_pose instead of the closed-form
  // estimate, with the solved shapes at their initial_weights; shapes of initial_weights that no
  // stage solves (e.g. anthropometric ones with anthropometric = false) are held fixed.
  // pose_stage = false skips the pose-only stage (it needs initial_pose).
  std::optional<schema::Pose> initial_pose;
  Weights initial_weights;
  bool pose_stage = true;
  int max_iterations = 100;  // per stage, FitOptions::max_iterations
  // Per stage, FitOptions::function_tolerance and parameter_tolerance (> 0). At 1e-6 the fitted
  // weights and angles of the bench's faces agree with those at 1e-10 to the printed digits, in
  // about half the iterations.
  double function_tolerance = 1e-6;
};

struct FittedAnnotation {
  schema::AnnotatedFace face;     // landmarks (N x 2), visibility, pose, camera, weights, offsets
  double fit_rms_px = 0;          // RMS point residual after step 2 (before the landing)
  double landed_rms_px = 0;       // RMS point residual of the final landmarks (about 0 with landing)
  double face_px = 0;             // the face's size that the priors are relative to (step 2), pixels
  std::vector<FitResult> stages;  // step 2's fits, in order
};

// Fails (kInvalid) as fit_sparse does (points, template), when width or height < 1, on an option
// out of range (field named), when a template triangle names a vertex out of range, or when the
// spline's system is singular (fewer than 3 points, or all on one line).
Result<FittedAnnotation> fit_annotation(const FaceTemplate& t, const std::vector<SparsePoint>& points, int width, int height,
                                        const FitAnnotationOptions& options = {});

}  // namespace avateer::face
