// avateer/tracker/head_pose.h — the head pose of a tracked face: the rigid motion that makes the
// 3D face template project onto the tracker's dense 2D landmarks (a perspective-n-point problem,
// solved with OpenCV's cv::solvePnP).
//
// What it solves. Given the N landmarks l_i (landmark i is template vertex i), the template points
// p_i (N x 3, template units: the neutral, or a shape evaluated with weights) and a pinhole camera,
// find the rotation R and translation t minimising
//
//     sum_{i in S}  | project(R p_i + t) - l_i |^2          (pixels^2; no robust loss)
//
// over the chosen vertices S (all, a subset, and / or those marked visible), where `project` is
// projection.h's pinhole (u = cx + f c.x / (-c.z), v = cy - f c.y / (-c.z)). Without a guess the
// start is closed form (EPnP by default, or SQPnP), refined by Levenberg-Marquardt
// (SOLVEPNP_ITERATIVE with useExtrinsicGuess); with a guess (the previous frame's pose) only the
// refinement runs, from the guess. A refinement from a guess that ends above
// `reinitialise_above_px` RMS is re-solved from scratch and the better of the two kept, so a bad
// guess (a lost track) cannot stick.
//
// Conventions (tests: tests/tracker/head_pose_test.cpp):
// - Landmarks: image pixels, x right, y DOWN, 0-based pixel centres (as everywhere in avateer).
// - Template and camera space: right-handed, +Y up, +Z out of the face toward the viewer; the
//   camera sits at the origin and looks down -Z (data-schema/pose.h). The pose maps template to
//   camera space, c = R p + t, scale 1, translation in template units. A face in front of the
//   camera has c.z < 0.
// - OpenCV's camera axes are x right, y DOWN, z FORWARD: X_cv = F c with F = diag(1, -1, -1) (a
//   half turn about x, so still a rotation). solvePnP returns (rvec, tvec) with X_cv = R_cv p +
//   t_cv; ours is R = F R_cv, t = F t_cv. That conversion is written once, in pose_from_opencv();
//   opencv_from_pose() is its inverse (the same F: F F = I), used only to hand solvePnP a guess.
// - HeadPose (the FaceFrame's, data-schema/wire.h): the same rotation as a float unit quaternion,
//   and the translation in METRES: template units times metres_per_unit(manifest.units), where
//   "m" = 1, "cm" = 0.01, "mm" = 0.001, and "unit" (a template of unknown scale) is TAKEN AS
//   METRES (factor 1): its HeadPose translation is then only right up to the template's scale.
// - Default camera (default_camera): focal max(W, H) px, principal point ((W - 1) / 2, (H - 1) / 2),
//   as blendshapes/fit_annotation.h's step 1.
//
//   const PoseTarget target = pose_target(tmpl).value();            // once: neutral, units
//   const schema::Camera cam = default_camera(frame.cols, frame.rows);
//   std::optional<schema::Pose> last;
//   for each frame:                                                  // landmarks: N x 2 pixels
//     HeadPoseOptions o;  o.initial_pose = last;  o.visible = tracked.visible;
//     Result<HeadPoseResult> r = estimate_head_pose(target, landmarks, cam, o);
//     if (r) { face_frame.head_pose = r->head_pose;  last = r->pose; }  else last.reset();
//
// Failure: every input is checked before OpenCV sees it, and refused with kInvalid (source
// "estimate_head_pose" / "pose_target", the field named): `landmarks` rows != target points, a
// non-finite landmark or point among the chosen ones (`landmarks[12]`, `target.points[3]`), a
// weak-perspective camera or a bad focal / principal point (`camera.model`, `camera.focal_px`),
// `options.vertices[k]` out of range or repeated, `options.visible` of the wrong size, fewer than
// kMinPnpPoints chosen points (`options.vertices` / `options.visible` / `landmarks`), a bad guess
// (`options.initial_pose`: non-finite, zero quaternion, or scale != 1), unknown units
// (`manifest.units`). solvePnP reporting no solution, or an OpenCV exception (degenerate points,
// e.g. all on one line), is kInvalid on `landmarks` with OpenCV's message; nothing is thrown.
// A solution is returned even when it fits badly: check rms_px (and behind_camera).
//
// Thread safety: pure functions; concurrent calls are independent. Nothing is printed.
// Cost, for the default template's 1,386 points (Release; tests print a timing line): about
// 0.9 ms from scratch (EPnP or SQPnP, then LM) and 0.5 ms from the last frame's pose.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string_view>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::tracker {

// solvePnP needs 4 points (EPnP) and LM on a generic 3D point set is ill-conditioned below 6, so
// fewer than 6 chosen points are refused.
inline constexpr int kMinPnpPoints = 6;

// The template points the pose is solved against, with their scale in metres.
struct PoseTarget {
  Eigen::MatrixX3d points;       // N x 3, template units (vertex i is landmark i)
  double metres_per_unit = 1.0;  // > 0: HeadPose.translation = pose.translation * metres_per_unit
};

// The factor to metres of a manifest's `units`: "m" 1, "cm" 0.01, "mm" 0.001, "unit" 1 (unknown
// scale, taken as metres). Anything else: kInvalid on `manifest.units`.
Result<double> metres_per_unit(std::string_view units);

// The target of template `t`: evaluate_shape(t, weights) (the neutral for no weights; e.g. the
// identity's anthropometric weights, or last frame's expression) and metres_per_unit of its
// manifest. Fails (kInvalid) when the weights name unknown shapes (evaluate_shape's error) or the
// units are unknown. Build it once per template (or per change of weights), not per frame.
Result<PoseTarget> pose_target(const face::FaceTemplate& t, const face::Weights& weights = {});

// A pinhole camera for a W x H image (W, H >= 1; otherwise a programmer error: printed, abort).
schema::Camera default_camera(int width, int height);

enum class PnpStart {
  kEpnp,   // cv::SOLVEPNP_EPNP: O(N), closed form
  kSqpnp,  // cv::SOLVEPNP_SQPNP: globally optimal, slower
};

struct HeadPoseOptions {
  // Which landmarks to use: `vertices` (empty: all N), then of those the ones with visible[i]
  // (empty: all). Invisible landmarks may hold any value, even NaN.
  std::vector<int> vertices;
  std::vector<bool> visible;
  // The previous frame's pose (template -> camera, scale 1): refine from it instead of solving
  // from scratch.
  std::optional<schema::Pose> initial_pose;
  PnpStart start = PnpStart::kEpnp;
  // A refinement from initial_pose ending above this RMS (px) is re-solved from scratch (the
  // better kept). +infinity: never.
  double reinitialise_above_px = 8.0;
};

struct HeadPoseResult {
  schema::Pose pose;               // template -> camera, c = R p + t, scale 1, template units
  schema::HeadPose head_pose;      // the same, float, translation in metres (FaceFrame)
  double rms_px = 0;               // sqrt(mean |face::project(pose) - l|^2) over the used points
  int points = 0;                  // landmarks used
  int behind_camera = 0;           // used points with c.z >= 0 (a solution with any is suspect)
  bool from_initial_pose = false;  // the kept solution was refined from options.initial_pose
};

// Solves the head pose (header comment). Fails as listed there; never throws.
Result<HeadPoseResult> estimate_head_pose(const PoseTarget& target, const Eigen::MatrixX2d& landmarks, const schema::Camera& camera,
                                          const HeadPoseOptions& options = {});

// OpenCV extrinsics: X_cv = R_cv p + t_cv with R_cv = Rodrigues(rvec), OpenCV camera axes.
struct OpenCvExtrinsics {
  Eigen::Vector3d rvec = Eigen::Vector3d::Zero();  // angle-axis, radians
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();  // template units
};

// THE conversion from OpenCV's camera axes (x right, y down, z forward) to ours (y up, camera
// looking down -Z): R = F Rodrigues(rvec), t = F tvec, F = diag(1, -1, -1); scale 1, rotation
// normalised. Requires finite rvec and tvec.
schema::Pose pose_from_opencv(const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec);

// Its inverse, for a pose of scale 1: rvec = Rodrigues(F R), tvec = F t. The scale is ignored
// (estimate_head_pose refuses a guess whose scale is not 1).
OpenCvExtrinsics opencv_from_pose(const schema::Pose& pose);

// The FaceFrame head pose of `pose` (scale 1): float rotation (normalised) and translation *
// metres_per_unit.
schema::HeadPose to_head_pose(const schema::Pose& pose, double metres_per_unit);

}  // namespace avateer::tracker
