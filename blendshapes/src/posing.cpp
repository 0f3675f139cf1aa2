#include "avateer/blendshapes/posing.h"

#include <algorithm>
#include <cmath>

#include "avateer/blendshapes/projection.h"

namespace avateer::face {
namespace {

// A uniform grid over the image plane holding, per cell, the triangles whose 2D bounding box
// touches it: the depth test looks only at triangles near each vertex.
class TriangleGrid {
 public:
  TriangleGrid(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& tris, const std::vector<bool>& usable) {
    lo_ = uv.colwise().minCoeff().transpose();
    const Eigen::Vector2d hi = uv.colwise().maxCoeff().transpose();
    const double extent = std::max((hi - lo_).maxCoeff(), 1e-12);
    cells_ = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(tris.rows()))), 1, 256);
    cell_ = extent / cells_ * (1 + 1e-9);
    bins_.resize(static_cast<std::size_t>(cells_) * cells_);
    for (Eigen::Index f = 0; f < tris.rows(); ++f) {
      if (!usable[f]) continue;
      Eigen::Vector2d a = uv.row(tris(f, 0)).transpose(), b = a;
      for (int c = 1; c < 3; ++c) {
        a = a.cwiseMin(uv.row(tris(f, c)).transpose());
        b = b.cwiseMax(uv.row(tris(f, c)).transpose());
      }
      const int x0 = cell_of(a.x() - lo_.x()), x1 = cell_of(b.x() - lo_.x());
      const int y0 = cell_of(a.y() - lo_.y()), y1 = cell_of(b.y() - lo_.y());
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) bins_[static_cast<std::size_t>(y) * cells_ + x].push_back(static_cast<int>(f));
      }
    }
  }
  const std::vector<int>& near(const Eigen::Vector2d& p) const {
    const int x = cell_of(p.x() - lo_.x()), y = cell_of(p.y() - lo_.y());
    return bins_[static_cast<std::size_t>(y) * cells_ + x];
  }

 private:
  int cell_of(double d) const { return std::clamp(static_cast<int>(d / cell_), 0, cells_ - 1); }
  Eigen::Vector2d lo_;
  double cell_ = 1;
  int cells_ = 1;
  std::vector<std::vector<int>> bins_;
};

}  // namespace

Eigen::MatrixX3d vertex_normals(const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& tris) {
  Eigen::MatrixX3d n = Eigen::MatrixX3d::Zero(v.rows(), 3);
  for (Eigen::Index f = 0; f < tris.rows(); ++f) {
    const Eigen::RowVector3d a = v.row(tris(f, 0)), b = v.row(tris(f, 1)), c = v.row(tris(f, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a);  // length = 2 x area
    for (int k = 0; k < 3; ++k) n.row(tris(f, k)) += area_normal;
  }
  for (Eigen::Index i = 0; i < n.rows(); ++i) {
    const double len = n.row(i).norm();
    if (len > 0) n.row(i) /= len;
  }
  return n;
}

Result<PosedFace> pose_face(const FaceTemplate& t, const FaceState& s, const VisibilityOptions& o) {
  auto shape = evaluate_shape(t, s.weights, s.offsets);
  if (!shape) return shape.error();
  PosedFace p;
  p.shape = std::move(shape).value();
  p.camera_points = to_camera(p.shape, s.pose);
  const Projection proj = project(p.camera_points, s.camera);
  p.landmarks = proj.pixels;
  p.visible = proj.in_front;
  p.camera_normals = vertex_normals(p.camera_points, t.triangles);
  const Eigen::Index n = p.shape.rows();
  const bool pinhole = s.camera.model == schema::CameraModel::kPinhole;

  if (o.backface_test) {
    const double cos_limit = -std::sin(o.backface_margin_deg * M_PI / 180.0);  // n . to_camera >= cos(90 + margin)
    for (Eigen::Index i = 0; i < n; ++i) {
      if (p.camera_normals.row(i).squaredNorm() == 0) continue;  // on no triangle: no opinion
      const Eigen::RowVector3d to_camera = pinhole ? Eigen::RowVector3d(-p.camera_points.row(i).normalized()) : Eigen::RowVector3d(0, 0, 1);
      if (p.camera_normals.row(i).dot(to_camera) < cos_limit) p.visible[i] = false;
    }
  }

  if (o.depth_test && t.triangles.rows() > 0) {
    // Depth along the viewing direction: -c.z (larger is farther). For a pinhole camera depth is
    // interpolated perspective-correctly (1/depth is linear in the image).
    Eigen::VectorXd depth = -p.camera_points.col(2);
    const double diag = (p.camera_points.colwise().maxCoeff() - p.camera_points.colwise().minCoeff()).norm();
    const double eps = o.depth_epsilon * std::max(diag, 1e-12);
    std::vector<bool> usable(static_cast<std::size_t>(t.triangles.rows()), true);
    for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
      for (int c = 0; c < 3; ++c) usable[f] = usable[f] && proj.in_front[t.triangles(f, c)];
    }
    const TriangleGrid grid(p.landmarks, t.triangles, usable);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!p.visible[i]) continue;
      const Eigen::Vector2d q = p.landmarks.row(i).transpose();
      for (int f : grid.near(q)) {
        const int a = t.triangles(f, 0), b = t.triangles(f, 1), c = t.triangles(f, 2);
        if (a == i || b == i || c == i) continue;
        const Eigen::Vector2d pa = p.landmarks.row(a).transpose(), pb = p.landmarks.row(b).transpose(), pc = p.landmarks.row(c).transpose();
        const double den = (pb - pa).x() * (pc - pa).y() - (pb - pa).y() * (pc - pa).x();
        if (std::abs(den) < 1e-18) continue;
        const double l1 = ((q - pa).x() * (pc - pa).y() - (q - pa).y() * (pc - pa).x()) / den;
        const double l2 = ((pb - pa).x() * (q - pa).y() - (pb - pa).y() * (q - pa).x()) / den;
        const double l0 = 1 - l1 - l2;
        if (l0 < 0 || l1 < 0 || l2 < 0) continue;
        double d;
        if (pinhole) {
          d = 1.0 / (l0 / depth[a] + l1 / depth[b] + l2 / depth[c]);
        } else {
          d = l0 * depth[a] + l1 * depth[b] + l2 * depth[c];
        }
        if (d < depth[i] - eps) {
          p.visible[i] = false;
          break;
        }
      }
    }
  }
  return p;
}

}  // namespace avateer::face
