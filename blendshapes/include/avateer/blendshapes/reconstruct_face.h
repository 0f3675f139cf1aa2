// avateer/blendshapes/reconstruct_face.h — the paper's Algorithm 2 (Apostolakis & Daras): the 3D
// face of an avatar rebuilt from the N 2D landmarks a tracker publishes, textured from the image.
//
// Landmark i is template vertex i, so the N landmarks become the N vertices of the template's mesh
// (its triangles unchanged) with per-vertex texture coordinates into the frame they came from.
//
// The paper's steps, and what each means here exactly (the paper is terse; these are decisions):
//   1. Texture coordinates  c_i = (x_i / W, 1 - y_i / H)  of the landmarks as given (pixels, x right,
//      y down, 0-based), W x H the image size. v is up, as face_template.h's uvs (OpenGL / OBJ).
//      This is the paper's formula: with 0-based pixel centres it samples half a pixel up and left
//      of the landmark ((x + 0.5) / W would hit the pixel centre); kept as written.
//   2. Alignment: the 2D similarity T (rotation, uniform scale, translation; no reflection)
//      minimising sum_i w_i |T(x_i) - F_i|^2 maps the landmarks onto the FRONTAL TEMPLATE SHAPE F
//      (weights: ReconstructOptions::alignment_weights, uniform by default).
//      (a) F, in pixels of a W x H image, is the template's neutral seen frontally:
//            F_i = (W/2 + k (X_i - X_mid),  H/2 - k (Y_i - Y_mid)),
//          (X_mid, Y_mid) the centre of the neutral's x-y bounding box and
//          k = kFrontalFill * min(W / width_X, H / height_Y), the face filling half the image.
//          This is face::project of the neutral with the identity pose and a weak-perspective
//          camera of focal k and principal point (W/2 - k X_mid, H/2 + k Y_mid); F is y down.
//   3. Pseudo-3D:  p_i = (x'_i / W - 0.5,  0.5 - y'_i / H,  Z_i),  x' = T(x) the aligned landmarks
//      and Z_i the template neutral's z.
//      (b) THIS is where image y-down becomes template y-up: the paper's (y'/H - 0.5) is negated,
//          so a landmark higher in the image (smaller y) gets a larger y here and in the result.
//          Nothing else flips: step 4's factors are positive.
//   4. Scale per dimension by s_model / s_asm.
//      (c) s_model_d is the standard deviation (over all N vertices, divided by N) of the template
//          neutral's coordinate d, s_asm_d that of the pseudo-3D shape's, for d = x and y. z is the
//          template's own, so its factor is 1. The result's x and y spread is therefore the
//          template's: the face's overall size and aspect are the template's, its layout the
//          landmarks'. (The standard deviation uses every landmark, so one stray point moves it
//          less than it would move an extent.)
//   5. Translate to the chin anchor.
//      (d) The whole shape is translated so that its chin-anchor vertex (manifest.chin_anchor)
//          lands on `anchor_position`: by default the template neutral's chin-anchor vertex
//          position, so an avatar attaches the face where it attaches the template; or an
//          attachment point given in template space and units.
// Consequence, tested: a frontal face (the neutral projected with a frontal pose by any weak-
// perspective camera, or by a pinhole camera when the neutral is flat) reconstructs to the
// template neutral itself (scale 1, no translation), whatever the in-plane rotation, scale and
// position of the face in the image; with a pinhole camera and depth, up to the perspective.
//
//   Result<ReconstructedFace> r = reconstruct_face(frame.landmarks, 640, 480, tmpl);
//   if (r) mesh.update(r->vertices, r->texcoords);   // N x 3 template units, N x 2 (u, v up)
//
// Thread safety: pure functions. Failure: kInvalid naming the field (landmarks count or values,
// image size, weights, chin anchor, a degenerate template or landmark set). Nothing is printed.
// Tests: tests/blendshapes/reconstruct_face_test.cpp.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::face {

// The frontal template shape's size: the neutral's x-y bounding box fills this fraction of the
// image's width or height, whichever is tighter. Any value > 0 gives the same reconstruction
// (steps 3-4 cancel it); one half keeps F well inside the image for inspection.
inline constexpr double kFrontalFill = 0.5;

// Step 2's least squares is numerics::fit_similarity_2d (numerics/similarity_2d.h): the similarity
// minimising sum_i w_i |T(from_i) - to_i|^2 in closed form.

// Step 1: N x 2 texture coordinates (u, v up) of N x 2 pixel landmarks in a width x height image.
// Requires width, height >= 1 (checked by reconstruct_face).
Eigen::MatrixX2d texture_coordinates(const Eigen::MatrixX2d& landmarks, int width, int height);

// Decision (a): the N x 2 frontal template shape F in pixels of a width x height image. Fails
// (kInvalid) when width or height < 1, or the neutral is empty, not finite, or flat in x or y.
Result<Eigen::MatrixX2d> frontal_template_shape(const FaceTemplate& t, int width, int height);

// Step 3: N x 3 pseudo-3D points from N x 2 aligned pixels and N depths (decision (b): y flipped).
Eigen::MatrixX3d pseudo_3d(const Eigen::MatrixX2d& aligned, int width, int height, const Eigen::VectorXd& z);

// Step 4's per-dimension factors s_model / s_asm (decision (c)): (sd_x(neutral) / sd_x(pseudo),
// sd_y(neutral) / sd_y(pseudo), 1). Fails (kInvalid) when a standard deviation is zero or the
// sizes differ.
Result<Eigen::Vector3d> template_scale_factors(const Eigen::MatrixX3d& pseudo, const Eigen::MatrixX3d& neutral);

struct ReconstructOptions {
  Eigen::VectorXd alignment_weights;               // step 2: N values >= 0, positive sum; empty: uniform
  std::optional<Eigen::Vector3d> anchor_position;  // step 5: template space and units; default: the
                                                   // neutral's chin-anchor vertex
};

struct ReconstructedFace {
  Eigen::MatrixX3d vertices;                              // N x 3, template space (+Y up) and units
  Eigen::MatrixX2d texcoords;                             // N x 2, (u, v), v up (step 1)
  numerics::Similarity2d alignment;                       // step 2: landmarks -> frontal template shape
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();        // step 4's factors
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // step 5: added after scaling
};

// Algorithm 2. `landmarks`: N x 2, N = t.vertex_count(), image pixels (x right, y down, 0-based);
// `width`, `height`: the image's size in pixels (>= 1); `t`: the template (its neutral and
// manifest.chin_anchor are used). Returns vertices = scale .* pseudo_3d + translation (per row).
// Fails (kInvalid) on a landmark count other than N, a non-finite landmark, width or height < 1,
// alignment weights of the wrong size or sign, a template without manifest.chin_anchor (needed
// with anchor_position too: it names the vertex that moves there), a non-finite anchor_position,
// a neutral flat in x or y, or landmarks that all coincide.
Result<ReconstructedFace> reconstruct_face(const Eigen::MatrixX2d& landmarks, int width, int height, const FaceTemplate& t,
                                           const ReconstructOptions& options = {});

}  // namespace avateer::face
