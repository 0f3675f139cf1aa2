// The closed-form start of the sparse fit (fit_sparse.h: estimate_initial_pose) and the iBUG-68
// observations of a template.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "estimate_initial_pose", field, what); }

std::string point_field(std::size_t j, const char* member) { return "points[" + std::to_string(j) + "]." + member; }

// Below this ratio of the smallest to the largest eigenvalue of the weighted scatter of the
// template points (squared units), they are treated as lying on a plane and the affine camera
// candidate is not tried: its third column would be fitted to noise. 1e-6 on eigenvalues is 1e-3
// on the spread, i.e. a face 1000 times thinner than wide.
constexpr double kMinScatterRatio = 1e-6;

// A spread (RMS distance to the centroid) below this fraction of the coordinates' magnitude is
// rounding noise (the centroid of equal points is not exactly that point), not a shape.
constexpr double kMinRelativeSpread = 1e-9;

// A candidate rotation (template -> camera) and weak scale k (normalised image units per template
// unit), fitted around the weighted centroids xbar (template) and abar (normalised image).
struct Candidate {
  Eigen::Matrix3d rotation;
  double k;
};

schema::Pose make_pose(const Candidate& c, const Eigen::Vector3d& xbar, const Eigen::Vector2d& abar, const schema::Camera& camera,
                       double pinhole_scale) {
  schema::Pose pose;
  pose.rotation = Eigen::Quaterniond(c.rotation).normalized();
  const Eigen::Vector3d rx = c.rotation * xbar;
  if (camera.model == schema::CameraModel::kWeakPerspective) {
    // f (s R x + t)_xy = f a  at the centroid:  s = k,  t_xy = abar - k (R xbar)_xy.
    pose.scale = c.k;
    pose.translation = Eigen::Vector3d(abar.x() - c.k * rx.x(), abar.y() - c.k * rx.y(), 0.0);
  } else {
    // (s / depth) = k, and the centroid C lies on the ray through abar at that depth.
    pose.scale = pinhole_scale;
    const double depth = pinhole_scale / c.k;
    const Eigen::Vector3d centroid(abar.x() * depth, abar.y() * depth, -depth);
    pose.translation = centroid - pinhole_scale * rx;
  }
  return pose;
}

}  // namespace

Result<schema::Pose> estimate_initial_pose(const Eigen::MatrixX3d& shape, const std::vector<SparsePoint>& points, const schema::Camera& camera,
                                           double pinhole_scale) {
  if (!(std::isfinite(camera.focal_px) && camera.focal_px > 0)) {
    return invalid("camera.focal_px", "expected a finite value > 0, found " + std::to_string(camera.focal_px));
  }
  if (!camera.principal_px.allFinite()) return invalid("camera.principal_px", "not finite");
  if (!(std::isfinite(pinhole_scale) && pinhole_scale > 0)) return invalid("pinhole_scale", "expected a finite value > 0");
  if (points.size() < 2) return invalid("points", "expected at least 2 points, found " + std::to_string(points.size()));
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixX3d x(n, 3);
  Eigen::MatrixX2d a(n, 2);
  Eigen::VectorXd w(n);
  for (std::size_t j = 0; j < points.size(); ++j) {
    const SparsePoint& p = points[j];
    const Eigen::Index r = static_cast<Eigen::Index>(j);
    if (p.vertex < 0 || p.vertex >= shape.rows()) {
      return invalid(point_field(j, "vertex"), "vertex " + std::to_string(p.vertex) + " out of range 0.." + std::to_string(shape.rows() - 1));
    }
    if (!p.pixel.allFinite()) return invalid(point_field(j, "pixel"), "not finite");
    if (!(std::isfinite(p.weight) && p.weight > 0)) return invalid(point_field(j, "weight"), "expected a finite value > 0");
    if (!shape.row(p.vertex).allFinite()) return invalid("shape", "vertex " + std::to_string(p.vertex) + " is not finite");
    x.row(r) = shape.row(p.vertex);
    // Normalised image coordinates, y up (template axes).
    a(r, 0) = (p.pixel.x() - camera.principal_px.x()) / camera.focal_px;
    a(r, 1) = -(p.pixel.y() - camera.principal_px.y()) / camera.focal_px;
    w(r) = p.weight;
  }
  const double wsum = w.sum();
  const Eigen::Vector3d xbar = (x.transpose() * w) / wsum;
  const Eigen::Vector2d abar = (a.transpose() * w) / wsum;
  const Eigen::MatrixX3d xc = x.rowwise() - xbar.transpose();
  const Eigen::MatrixX2d ac = a.rowwise() - abar.transpose();
  const double image_spread = (ac.rowwise().squaredNorm().array() * w.array()).sum();
  const double template_spread = (xc.leftCols<2>().rowwise().squaredNorm().array() * w.array()).sum();
  const double pixel_magnitude =
      a.cwiseAbs().maxCoeff() + std::abs(camera.principal_px.x() / camera.focal_px) + std::abs(camera.principal_px.y() / camera.focal_px);
  if (!(std::sqrt(image_spread / wsum) > kMinRelativeSpread * pixel_magnitude)) return invalid("points", "all points are at one pixel");
  if (!(std::sqrt(template_spread / wsum) > kMinRelativeSpread * x.cwiseAbs().maxCoeff())) {
    return invalid("shape", "the template points have no spread in x, y");
  }

  std::vector<Candidate> candidates;
  // 1. 2D similarity of the template's (x, y) onto a:  a = k Rz(theta) x_xy  (closed form).
  {
    double num_a = 0, num_b = 0;
    for (Eigen::Index r = 0; r < n; ++r) {
      num_a += w(r) * (xc(r, 0) * ac(r, 0) + xc(r, 1) * ac(r, 1));
      num_b += w(r) * (xc(r, 0) * ac(r, 1) - xc(r, 1) * ac(r, 0));
    }
    double k = std::hypot(num_a, num_b) / template_spread;
    const double theta = std::atan2(num_b, num_a);
    // Uncorrelated points give k = 0; fall back to the ratio of the spreads so depth stays finite.
    if (!(k > 0)) k = std::sqrt(image_spread / template_spread);
    candidates.push_back({Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix(), k});
  }
  // 2. Affine camera a = M x (centred), projected onto the nearest scaled rotation.
  if (n >= 4) {
    const Eigen::Matrix3d scatter = xc.transpose() * w.asDiagonal() * xc;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
    if (ev(2) > 0 && ev(0) > kMinScatterRatio * ev(2)) {
      const Eigen::Matrix<double, 3, 2> cross = xc.transpose() * w.asDiagonal() * ac;
      const Eigen::Matrix<double, 2, 3> m = scatter.ldlt().solve(cross).transpose();
      const Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const double k = 0.5 * (svd.singularValues()(0) + svd.singularValues()(1));
      if (k > 0) {
        const Eigen::Matrix<double, 2, 3> r2 = svd.matrixU() * svd.matrixV().leftCols<2>().transpose();
        Eigen::Matrix3d rot;
        rot.row(0) = r2.row(0);
        rot.row(1) = r2.row(1);
        rot.row(2) = r2.row(0).cross(r2.row(1));
        // Keep it only if the face's +Z (out of the face) points toward the camera.
        if (rot(2, 2) > 0) candidates.push_back({rot, k});
      }
    }
  }

  // The candidate with the smallest weighted squared error under the real camera.
  schema::Pose best;
  double best_error = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) {
    const schema::Pose pose = make_pose(c, xbar, abar, camera, pinhole_scale);
    const Projection proj = project(x, pose, camera);
    double error = 0;
    for (Eigen::Index r = 0; r < n; ++r) {
      error += w(r) * (proj.pixels.row(r) - points[static_cast<std::size_t>(r)].pixel.transpose()).squaredNorm();
    }
    if (error < best_error) {
      best_error = error;
      best = pose;
    }
  }
  if (!std::isfinite(best_error) || !best.translation.allFinite() || !std::isfinite(best.scale)) {
    return invalid("points", "no finite start pose: the points are degenerate");
  }
  return best;
}

Result<std::vector<SparsePoint>> ibug68_points(const FaceTemplate& t, const Eigen::MatrixX2d& points68, const std::vector<double>& weights) {
  const auto fail = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "ibug68_points", field, what); };
  if (t.manifest.ibug68.size() != static_cast<std::size_t>(schema::kIbug68Count)) {
    return fail("manifest.ibug68", "template \"" + t.manifest.id + "\" has no 68-point correspondence");
  }
  if (points68.rows() != schema::kIbug68Count) {
    return fail("points68", "expected 68 points, found " + std::to_string(points68.rows()));
  }
  if (!weights.empty() && weights.size() != static_cast<std::size_t>(schema::kIbug68Count)) {
    return fail("weights", "expected 0 or 68 weights, found " + std::to_string(weights.size()));
  }
  std::vector<SparsePoint> out;
  out.reserve(schema::kIbug68Count);
  for (int k = 0; k < schema::kIbug68Count; ++k) {
    if (!points68.row(k).allFinite()) return fail("points68[" + std::to_string(k) + "]", "not finite");
    const double wk = weights.empty() ? 1.0 : weights[static_cast<std::size_t>(k)];
    if (!(std::isfinite(wk) && wk > 0)) return fail("weights[" + std::to_string(k) + "]", "expected a finite value > 0");
    out.push_back({t.manifest.ibug68[static_cast<std::size_t>(k)], points68.row(k).transpose(), wk});
  }
  return out;
}

}  // namespace avateer::face
