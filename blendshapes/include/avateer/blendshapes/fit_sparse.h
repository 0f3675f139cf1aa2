// avateer/blendshapes/fit_sparse.h — fitting the face template to sparse 2D points: the pose, and
// optionally blendshape weights, that make chosen template vertices project onto observed pixels.
//
// What it solves. Given P observations (vertex v_j, pixel q_j, weight w_j) and a camera, find the
// pose (R, t, s) and the weights b of the chosen shapes K minimising
//
//     sum_j  rho( w_j |project(s R x_j(b) + t) - q_j|^2 )  +  sum_k ( lambda * (b_k - mu_k) )^2
//     subject to  lower_k <= b_k <= upper_k,
//
//     x_j(b) = base(v_j) + sum_k b_k delta_k(v_j),   base = evaluate_shape(t, held weights),
//
// where `project` is exactly projection.h's (pinhole or weak perspective; pixels, x right, y down),
// rho is the identity or a robust loss (on the points only), lambda the prior strength (per
// group, WeightPrior) and mu the prior means. It is solved with Ceres (Levenberg-Marquardt on the
// dense normal equations, bounds on the weights), the rotation as an angle-axis vector inside the
// solver and a quaternion outside. The derivatives are analytic (src/fit_sparse_cost.cpp: the
// rotation's by dual numbers through fit_model::rotate, once per evaluation; the weights' by the
// chain rule through the vertex); only the observed vertices' data is gathered, so a call costs
// the same for a template of 500 or 50,000 vertices.
//
// Which pose parameters move:
// - pinhole: rotation and translation (x, y, z). The scale is NOT observable with the depth free
//   (scaling s and t together gives the same image), so it stays at the initial pose's scale (1 by
//   default) and translation.z carries the distance. Optionally the focal length (solve_focal).
// - weak perspective: rotation, translation x and y, and the scale. translation.z changes nothing
//   in the image, so it stays at the initial pose's (0 for the closed-form start).
//
// Initialisation (estimate_initial_pose) is closed form, with no RANSAC: the points are mapped to
// normalised, y-up coordinates a_j = ((u - cx) / f, -(v - cy) / f), and two weak-perspective
// candidates are fitted by weighted least squares around the centroids:
//   1. a 2D similarity of the template's (x, y) onto a (a frontal start: rotation about z only);
//   2. an affine camera a = M x + m (needs >= 4 points not on one plane), projected onto the
//      nearest scaled rotation (SVD of M: R's first two rows = U V^T, scale = mean singular value,
//      third row = their cross product), kept only when the face then looks toward the camera.
// The candidate with the smaller weighted residual (under the real camera) wins. For a pinhole the
// weak scale k = s / depth gives the depth of the points' centroid, depth = s / k, and the centroid
// sits on its viewing ray: C = (a_x depth, a_y depth, -depth). A frontal default face at any in-plane
// rotation, distance and position is therefore started within reach of the solver.
//
// Weights. The shapes solved for are those named in `shapes` plus every shape of `groups`. A shape
// may be a combination (a FAP), whose delta is the combination of its parts' deltas; solving a
// combination together with one of its parts is refused (the two would not be separable). Weights
// in `initial_weights` of shapes not solved for are held fixed (they shape `base`). A shape the
// points cannot see (no chosen vertex moves, or, under a frontal weak-perspective view, it moves
// only z) is set by its prior alone; with the prior off its weight is arbitrary within its bounds.
// Default bounds, by group (default_bounds): expression [0, 1] (an action unit is off or on, its
// opposite is another unit), anthropometric [-1, 1] (identity is a signed deviation from the mean
// face), fap [-1, 1] (MPEG-4 FAP amplitudes are signed), caricature [0, 1] (exaggeration only).
//
//   std::vector<SparsePoint> pts = ibug68_points(tmpl, pts68).value();   // manifest.ibug68
//   FitOptions o;  o.groups = {schema::BlendshapeGroup::kExpression};
//   Result<FitResult> r = fit_sparse(tmpl, pts, camera, o);
//   if (r) { annotation_face.pose = r->pose; annotation_face.weights = r->weights; }
//
// Failure: invalid input is refused BEFORE the solver sees it (kInvalid, the field named, e.g.
// `points[3].pixel`, `options.shapes[0]`, `options.bounds.AU26`). A solve that does not converge
// in max_iterations is not an error: the result says so (converged = false) with Ceres's message.
// Thread safety: pure functions; concurrent calls are independent. Nothing is printed.
// Tests: tests/blendshapes/fit_sparse_test.cpp (unit), fit_data_test.cpp (faces68).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/template_manifest.h"

namespace avateer::face {

// One observation: template vertex `vertex` is seen at `pixel`.
struct SparsePoint {
  int vertex = 0;                                   // 0 .. N-1
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // image pixels, x right, y down, 0-based
  double weight = 1.0;                              // > 0; multiplies the point's squared error
};

// The 68 iBUG points (68 x 2, 0-based pixels, 300-W order) as observations of the template's
// manifest.ibug68 vertices. `weights` is empty (all 1) or 68 values > 0. Fails (kInvalid) when the
// template has no ibug68 map, or on a wrong count or a non-finite value (field named).
Result<std::vector<SparsePoint>> ibug68_points(const FaceTemplate& t, const Eigen::MatrixX2d& points68, const std::vector<double>& weights = {});

struct WeightBounds {
  double lower = 0;
  double upper = 1;
  bool operator==(const WeightBounds&) const = default;
};

// The default bounds of a shape of group `g` (see the header comment).
WeightBounds default_bounds(schema::BlendshapeGroup g);

// A zero-mean (by default) Gaussian prior on every solved weight: the residual
// strength_px * (b_k - mean_k) is added to the pixel residuals, so a weight change of 1 costs as
// much as strength_px pixels of error at one point. Equivalent to a prior of standard deviation
// sigma_px / strength_px on the weight when the points' error has standard deviation sigma_px.
struct WeightPrior {
  bool enabled = true;
  double strength_px = 1.0;  // >= 0, pixels per unit weight
  // Per group (>= 0): the strength of every solved shape of that group, instead of strength_px.
  std::map<schema::BlendshapeGroup, double> group_strength_px;
  std::map<std::string, double> mean;  // solved shape -> prior mean; absent: 0
};

enum class RobustLoss {
  kNone,    // plain least squares
  kHuber,   // quadratic up to loss_scale_px, linear beyond
  kCauchy,  // log(1 + (r / loss_scale_px)^2)
};

struct FitOptions {
  // What to solve for. Empty shapes and groups: the pose only.
  std::vector<std::string> shapes;              // manifest blendshape names
  std::vector<schema::BlendshapeGroup> groups;  // every manifest shape of these groups

  // Where to start. No initial_pose: the closed-form estimate (header comment), computed on the
  // shape given by initial_weights. Solved shapes start at their initial weight (0 if absent),
  // clamped into their bounds; other shapes named here are held fixed.
  std::optional<schema::Pose> initial_pose;
  Weights initial_weights;

  WeightPrior prior;                           // enabled = false switches it off
  bool bounded = true;                         // false: no bounds on any weight
  std::map<std::string, WeightBounds> bounds;  // solved shape -> bounds, overriding default_bounds

  // Bounded Levenberg-Marquardt crawls while weights sit on a bound that the points push against
  // (each step is computed as if they could move, then clipped). true: those weights are held on
  // their bound and the rest solved, the held set then updated from the cost's gradient (the KKT
  // conditions: released when moving inward would lower the cost, held when a free weight ends on
  // a bound pushed outward) until it no longer changes, in at most 4 solves sharing
  // max_iterations; `converged` only when it settled. From a start whose held set is already right
  // (a tracker's next frame) a fit then converges in a few iterations instead of running to the
  // limit. false: one bounded solve.
  bool hold_bound_weights = false;

  RobustLoss loss = RobustLoss::kNone;
  double loss_scale_px = 2.0;  // > 0, where the robust loss departs from quadratic

  bool solve_focal = false;  // pinhole only: also solve camera.focal_px

  int max_iterations = 100;            // >= 0 (0: return the start)
  double function_tolerance = 1e-10;   // > 0, relative cost change (Ceres)
  double parameter_tolerance = 1e-10;  // > 0, relative step size (Ceres)
  double gradient_tolerance = 1e-12;   // > 0, max-norm of the projected gradient (Ceres)
};

// Checks what can be checked without the template: finite, positive tolerances, prior strengths
// (strength_px and each group's) >= 0, loss scale > 0, bounds lower <= upper and finite, max_iterations >= 0. Field named.
Status validate(const FitOptions& options);

struct FitResult {
  schema::Pose pose;                // template -> camera (c = s R p + t), rotation normalised
  schema::Camera camera;            // the camera given; focal_px the solved one if solve_focal
  Weights weights;                  // every solved shape (within its bounds when bounded), and the held ones
  std::vector<std::string> solved;  // the shapes solved for, in manifest order
  schema::Pose initial_pose;        // where the solver started
  Eigen::MatrixX2d projected;       // P x 2 pixels: each point's vertex of the fitted shape, projected
  Eigen::VectorXd residuals_px;     // P: |projected_j - pixel_j|, pixels, unweighted
  double rms_px = 0;                // sqrt(mean_j residuals_px_j^2)
  double initial_rms_px = 0;        // the same at the start
  int behind_camera = 0;            // pinhole: points whose vertex ends at c.z >= 0
  int iterations = 0;               // Levenberg-Marquardt iterations
  bool converged = false;           // a Ceres tolerance was met (not the iteration limit)
  std::string termination;          // Ceres's termination message
  double initial_cost = 0;          // Ceres cost 1/2 sum r^2 (weighted, robust, prior) at start and end
  double final_cost = 0;

  // One line: "fit_sparse: converged in 7 iterations, RMS 0.41 px (start 12.3 px), 68 points, 6 shapes, ..."
  std::string report() const;
};

// Fits `t` to `points` seen by `camera` (see the header comment).
// Preconditions, each checked and refused with kInvalid naming the field: of the template, what the
// fit reads (not the whole of validate(t), which costs a millisecond): N x 3 neutral vertices, N
// the manifest's count, finite at the observed vertices, and every solved or held shape (a
// combination: each part) with an N x 3 morph target, finite at the observed vertices; points non-empty, vertex in range, pixel finite, weight finite
// and > 0; 2 P >= the number of unknowns (6 pose + K weights + focal); camera focal_px > 0 and finite, principal point finite; solve_focal only with
// a pinhole; shape names known, no combination solved with its part; initial_weights, bounds and prior means name known (for bounds and means:
// solved) shapes; initial_pose finite with a non-zero quaternion and scale > 0; the points not all at one pixel.
Result<FitResult> fit_sparse(const FaceTemplate& t, const std::vector<SparsePoint>& points, const schema::Camera& camera,
                             const FitOptions& options = {});

// The closed-form start (header comment) for template points `shape` (N x 3, e.g. the neutral).
// Pinhole: the pose has scale `pinhole_scale`; weak perspective: translation.z = 0.
// Fails (kInvalid) on fewer than 2 points, bad indices or values, or points (image or template)
// with no spread.
Result<schema::Pose> estimate_initial_pose(const Eigen::MatrixX3d& shape, const std::vector<SparsePoint>& points, const schema::Camera& camera,
                                           double pinhole_scale = 1.0);

// The fit's camera model, templated on the scalar so that it can run on dual numbers
// (src/fit_sparse_cost.cpp differentiates `rotate` with ceres::Jet). It is the formula of
// projection.h written once more with the rotation as an angle-axis vector (radians, axis * angle;
// Rodrigues' formula, first order below |angle|^2 = machine epsilon, as Ceres's
// AngleAxisRotatePoint) and the focal length as a parameter; tests/blendshapes/fit_sparse_test.cpp
// checks that it equals to_camera + project to 1e-12 px, and that the fit's analytic derivatives
// equal its numerical ones. Callers do not need it.
namespace fit_model {

template <class T>
void rotate(const T angle_axis[3], const T p[3], T out[3]) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = angle_axis[0] * angle_axis[0] + angle_axis[1] * angle_axis[1] + angle_axis[2] * angle_axis[2];
  if (theta2 > T(std::numeric_limits<double>::epsilon())) {
    const T theta = sqrt(theta2);
    const T c = cos(theta), s = sin(theta);
    const T w[3] = {angle_axis[0] / theta, angle_axis[1] / theta, angle_axis[2] / theta};
    const T w_x_p[3] = {w[1] * p[2] - w[2] * p[1], w[2] * p[0] - w[0] * p[2], w[0] * p[1] - w[1] * p[0]};
    const T k = (w[0] * p[0] + w[1] * p[1] + w[2] * p[2]) * (T(1) - c);
    for (int i = 0; i < 3; ++i) out[i] = p[i] * c + w_x_p[i] * s + w[i] * k;
  } else {
    // R ~ I + [angle_axis]x: exact to first order, and differentiable at zero.
    const T a_x_p[3] = {angle_axis[1] * p[2] - angle_axis[2] * p[1], angle_axis[2] * p[0] - angle_axis[0] * p[2],
                        angle_axis[0] * p[1] - angle_axis[1] * p[0]};
    for (int i = 0; i < 3; ++i) out[i] = p[i] + a_x_p[i];
  }
}

// pixel = project(scale * R(angle_axis) * point + translation) with `camera` but focal `focal`.
template <class T>
void project_point(const T angle_axis[3], const T translation[3], const T& scale, const T& focal, const T point[3], const schema::Camera& camera,
                   T pixel[2]) {
  using std::abs;
  T r[3];
  rotate(angle_axis, point, r);
  const T c[3] = {scale * r[0] + translation[0], scale * r[1] + translation[1], scale * r[2] + translation[2]};
  const T cx(camera.principal_px.x()), cy(camera.principal_px.y());
  if (camera.model == schema::CameraModel::kPinhole) {
    const T depth = abs(-c[2]);
    const T d = depth < T(1e-12) ? T(1e-12) : depth;  // projection.h: max(|depth|, 1e-12)
    pixel[0] = cx + focal * c[0] / d;
    pixel[1] = cy - focal * c[1] / d;
  } else {
    pixel[0] = cx + focal * c[0];
    pixel[1] = cy - focal * c[1];
  }
}

}  // namespace fit_model
}  // namespace avateer::face
