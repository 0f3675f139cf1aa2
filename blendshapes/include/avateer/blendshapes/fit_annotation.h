// avateer/blendshapes/fit_annotation.h — a dense annotation of a face from its sparse points: the
// template fitted to them (fit_sparse.h), then, optionally, warped so that the points' own
// vertices land exactly on them. The annotator's auto-fit and the trainer's densification of
// 68-point ground truth both use it.
//
// Steps:
//   1. The camera: a pinhole of focal max(W, H) px with the principal point at the image centre
//      ((W - 1) / 2, (H - 1) / 2), unless options.camera is given.
//   2. fit_sparse in stages, each starting where the last ended: the pose alone; then the
//      expression shapes; then the anthropometric ones too (priors on, FitOptions defaults
//      otherwise). Each stage only lowers the cost (fit_sparse.h).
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
  std::optional<schema::Camera> camera;   // default: step 1
  bool expressions = true;                // stage 2
  bool anthropometric = true;             // stage 3
  bool land_points = true;                // step 3
  double prior_strength_px = 1.0;         // FitOptions::prior.strength_px of stages 2 and 3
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
  int max_iterations = 100;               // per stage, FitOptions::max_iterations
};

struct FittedAnnotation {
  schema::AnnotatedFace face;      // landmarks (N x 2), visibility, pose, camera, weights, offsets
  double fit_rms_px = 0;           // RMS point residual after step 2 (before the landing)
  double landed_rms_px = 0;        // RMS point residual of the final landmarks (about 0 with landing)
  std::vector<FitResult> stages;   // step 2's fits, in order
};

// Fails (kInvalid) as fit_sparse does (points, template), when width or height < 1, or when
// the spline's system is singular (fewer than 3 points, or all on one line).
Result<FittedAnnotation> fit_annotation(const FaceTemplate& t, const std::vector<SparsePoint>& points, int width, int height,
                                        const FitAnnotationOptions& options = {});

}  // namespace avateer::face
