// Head pose by cv::solvePnP against the face template (head_pose.h). OpenCV's calib3d is used
// here only; its exceptions stop in this file.
#include "avateer/tracker/head_pose.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <string>
#include <utility>

#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/vertex_selection.h"
#include "avateer/data_schema/check.h"
// OpenCV's Eigen bridge needs Eigen first.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

namespace avateer::tracker {
namespace {

constexpr const char* kSource = "estimate_head_pose";

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, kSource, field, what); }

// OpenCV camera axes from ours and back: X_cv = F c, F = diag(1, -1, -1) = F^-1.
Eigen::Matrix3d flip_yz() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

bool finite_pose(const schema::Pose& p) { return p.rotation.coeffs().allFinite() && p.translation.allFinite() && std::isfinite(p.scale); }

// The indices of the landmarks to use, or the error naming the option that is wrong.
Result<std::vector<int>> chosen_vertices(int n, const HeadPoseOptions& o) {
  auto out = face::select_vertices(n, o.vertices, o.visible, kSource);
  if (!out) return out;
  return out;
}

Status validate_inputs(const PoseTarget& target, const Eigen::MatrixX2d& landmarks, const schema::Camera& camera, const HeadPoseOptions& o) {
  const Eigen::Index n = target.points.rows();
  if (n == 0) return invalid("target.points", "empty: expected N x 3 template points");
  if (landmarks.rows() != n) {
    return invalid("landmarks", "expected " + std::to_string(n) + " rows (one per template vertex), found " + std::to_string(landmarks.rows()));
  }
  if (!std::isfinite(target.metres_per_unit) || target.metres_per_unit <= 0) {
    return invalid("target.metres_per_unit", "expected a finite value > 0, found " + std::to_string(target.metres_per_unit));
  }
  if (camera.model != schema::CameraModel::kPinhole) return invalid("camera.model", "solvePnP needs a pinhole camera, found weak perspective");
  if (!std::isfinite(camera.focal_px) || camera.focal_px <= 0) {
    return invalid("camera.focal_px", "expected a finite value > 0, found " + std::to_string(camera.focal_px));
  }
  if (!camera.principal_px.allFinite()) return invalid("camera.principal_px", "not finite");
  if (o.initial_pose) {
    const schema::Pose& p = *o.initial_pose;
    if (!finite_pose(p)) return invalid("options.initial_pose", "not finite");
    if (p.rotation.norm() < 1e-12) return invalid("options.initial_pose.rotation", "zero quaternion");
    if (std::abs(p.scale - 1.0) > 1e-9) {
      return invalid("options.initial_pose.scale", "expected 1 (the pose of estimate_head_pose), found " + std::to_string(p.scale));
    }
  }
  if (!(o.reinitialise_above_px >= 0)) return invalid("options.reinitialise_above_px", "expected >= 0 (or +infinity)");
  return Ok{};
}

struct Solution {
  schema::Pose pose;
  double rms_px = std::numeric_limits<double>::infinity();
  int behind = 0;
};

// RMS (face::project, our convention) of the chosen points under `pose`.
Solution score(const schema::Pose& pose, const Eigen::MatrixX3d& points, const Eigen::MatrixX2d& pixels, const schema::Camera& camera) {
  Solution s;
  s.pose = pose;
  const Eigen::MatrixX3d cam = face::to_camera(points, pose);
  const face::Projection p = face::project(cam, camera);
  s.rms_px = std::sqrt((p.pixels - pixels).rowwise().squaredNorm().mean());
  s.behind = static_cast<int>(std::count(p.in_front.begin(), p.in_front.end(), false));
  if (!std::isfinite(s.rms_px)) s.rms_px = std::numeric_limits<double>::infinity();
  return s;
}

// One solvePnP run: from the guess (ITERATIVE, useExtrinsicGuess) or from scratch (EPnP / SQPnP,
// then the same ITERATIVE refinement). Returns false when OpenCV finds nothing.
bool run_pnp(const cv::Mat& object, const cv::Mat& image, const cv::Matx33d& k, const OpenCvExtrinsics* guess, PnpStart start,
             OpenCvExtrinsics& out) {
  cv::Mat rvec(3, 1, CV_64F), tvec(3, 1, CV_64F);
  if (guess) {
    cv::eigen2cv(guess->rvec, rvec);
    cv::eigen2cv(guess->tvec, tvec);
  } else {
    const int flag = start == PnpStart::kSqpnp ? cv::SOLVEPNP_SQPNP : cv::SOLVEPNP_EPNP;
    if (!cv::solvePnP(object, image, k, cv::noArray(), rvec, tvec, false, flag)) return false;
  }
  if (!cv::solvePnP(object, image, k, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE)) return false;
  rvec.convertTo(rvec, CV_64F);
  tvec.convertTo(tvec, CV_64F);
  cv::cv2eigen(rvec.reshape(1, 3), out.rvec);
  cv::cv2eigen(tvec.reshape(1, 3), out.tvec);
  return out.rvec.allFinite() && out.tvec.allFinite();
}

}  // namespace

Result<double> metres_per_unit(std::string_view units) {
  if (units == "m" || units == "unit") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  return Error(ErrorKind::kInvalid, "pose_target", "manifest.units",
               "expected \"m\", \"cm\", \"mm\" or \"unit\", found \"" + std::string(units) + "\"");
}

Result<PoseTarget> pose_target(const face::FaceTemplate& t, const face::Weights& weights) {
  Result<double> m = metres_per_unit(t.manifest.units);
  if (!m) return m.error();
  Result<Eigen::MatrixX3d> shape = face::evaluate_shape(t, weights);
  if (!shape) return shape.error();
  PoseTarget out;
  out.points = std::move(shape).value();
  out.metres_per_unit = *m;
  return out;
}

schema::Camera default_camera(int width, int height) {
  AVATEER_CHECK(width >= 1 && height >= 1) << "avateer::tracker::default_camera: width and height must be >= 1, found " << width << " x " << height;
  schema::Camera c;
  c.model = schema::CameraModel::kPinhole;
  c.focal_px = static_cast<double>(std::max(width, height));
  c.principal_px = {(width - 1) / 2.0, (height - 1) / 2.0};
  return c;
}

schema::Pose pose_from_opencv(const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec) {
  const double angle = rvec.norm();
  const Eigen::Matrix3d r_cv = angle > 0 ? Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  schema::Pose p;
  p.rotation = Eigen::Quaterniond(flip_yz() * r_cv).normalized();
  p.translation = flip_yz() * tvec;
  p.scale = 1.0;
  return p;
}

OpenCvExtrinsics opencv_from_pose(const schema::Pose& pose) {
  const Eigen::AngleAxisd aa(flip_yz() * pose.rotation.normalized().toRotationMatrix());
  OpenCvExtrinsics e;
  e.rvec = aa.axis() * aa.angle();
  e.tvec = flip_yz() * pose.translation;
  return e;
}

schema::HeadPose to_head_pose(const schema::Pose& pose, double metres_per_unit) {
  schema::HeadPose h;
  h.rotation = pose.rotation.normalized().cast<float>();
  h.translation = (pose.translation * metres_per_unit).cast<float>();
  return h;
}

Result<HeadPoseResult> estimate_head_pose(const PoseTarget& target, const Eigen::MatrixX2d& landmarks, const schema::Camera& camera,
                                          const HeadPoseOptions& options) {
  if (Status s = validate_inputs(target, landmarks, camera, options); !s) return s.error();
  Result<std::vector<int>> chosen = chosen_vertices(static_cast<int>(target.points.rows()), options);
  if (!chosen) return chosen.error();
  const std::vector<int>& idx = *chosen;
  if (static_cast<int>(idx.size()) < kMinPnpPoints) {
    const std::string field = !options.vertices.empty() ? "options.vertices" : !options.visible.empty() ? "options.visible" : "landmarks";
    return invalid(field, "expected at least " + std::to_string(kMinPnpPoints) + " chosen points, found " + std::to_string(idx.size()));
  }

  // The chosen points, checked, as Eigen (for scoring) and as OpenCV matrices (for solvePnP).
  const int p = static_cast<int>(idx.size());
  Eigen::MatrixX3d pts(p, 3);
  Eigen::MatrixX2d pix(p, 2);
  cv::Mat object(p, 1, CV_64FC3), image(p, 1, CV_64FC2);
  for (int j = 0; j < p; ++j) {
    const int v = idx[static_cast<std::size_t>(j)];
    if (!target.points.row(v).allFinite()) return invalid("target.points[" + std::to_string(v) + "]", "not finite");
    if (!landmarks.row(v).allFinite()) return invalid("landmarks[" + std::to_string(v) + "]", "not finite");
    pts.row(j) = target.points.row(v);
    pix.row(j) = landmarks.row(v);
    object.at<cv::Vec3d>(j) = cv::Vec3d(pts(j, 0), pts(j, 1), pts(j, 2));
    image.at<cv::Vec2d>(j) = cv::Vec2d(pix(j, 0), pix(j, 1));
  }
  const cv::Matx33d k(camera.focal_px, 0, camera.principal_px.x(), 0, camera.focal_px, camera.principal_px.y(), 0, 0, 1);

  Solution best;
  bool from_guess = false;
  try {
    if (options.initial_pose) {
      const OpenCvExtrinsics guess = opencv_from_pose(*options.initial_pose);
      OpenCvExtrinsics e;
      if (run_pnp(object, image, k, &guess, options.start, e)) {
        best = score(pose_from_opencv(e.rvec, e.tvec), pts, pix, camera);
        from_guess = true;
      }
    }
    if (!from_guess || best.rms_px > options.reinitialise_above_px || best.behind > 0) {
      OpenCvExtrinsics e;
      if (run_pnp(object, image, k, nullptr, options.start, e)) {
        const Solution fresh = score(pose_from_opencv(e.rvec, e.tvec), pts, pix, camera);
        const bool better = fresh.behind < best.behind || (fresh.behind == best.behind && fresh.rms_px < best.rms_px);
        if (!from_guess || better) {
          best = fresh;
          from_guess = false;
        }
      }
    }
  } catch (const cv::Exception& e) {
    return invalid("landmarks", std::string("cv::solvePnP failed: ") + e.what());
  }
  if (!std::isfinite(best.rms_px)) return invalid("landmarks", "cv::solvePnP found no pose (degenerate points?)");

  HeadPoseResult out;
  out.pose = best.pose;
  out.head_pose = to_head_pose(best.pose, target.metres_per_unit);
  out.rms_px = best.rms_px;
  out.points = p;
  out.behind_camera = best.behind;
  out.from_initial_pose = from_guess;
  return out;
}

}  // namespace avateer::tracker
