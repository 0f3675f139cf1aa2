// avateer/data_schema/pose.h — the pose and camera stored in annotations (and used by blendshapes/).
//
// Conventions (DESIGN.md; tested in tests/blendshapes/projection_test.cpp):
// - Template space: right-handed; +X is the viewer's right when the face looks at the viewer (so
//   the face's own left), +Y up, +Z out of the face toward the viewer.
//   Units are the template's (manifest "units").
// - Camera space has the same axes; the camera sits at the origin and looks down -Z.
// - A pose maps a template point p to camera space:  c = scale * R * p + t.
//   R is a unit quaternion, stored on disk as [w, x, y, z].
// - Image space: x to the right, y DOWN, pixels, 0-based pixel centres. The y flip happens here, in
//   the projection, and nowhere else:
//     pinhole:          u = cx + f * c.x / (-c.z),   v = cy - f * c.y / (-c.z)   (needs c.z < 0)
//     weak perspective: u = cx + f * c.x,            v = cy - f * c.y
//   This equals cv::projectPoints with OpenCV's camera axes (x right, y down, z forward), which are
//   ours with Y and Z negated: X_cv = (c.x, -c.y, -c.z).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace avateer::schema {

struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // unit quaternion
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         // template units
  double scale = 1.0;                                            // > 0

  bool operator==(const Pose& o) const { return rotation.coeffs() == o.rotation.coeffs() && translation == o.translation && scale == o.scale; }
};

enum class CameraModel { kPinhole, kWeakPerspective };

struct Camera {
  CameraModel model = CameraModel::kPinhole;
  double focal_px = 1000.0;                                // pixels per unit at depth 1 (pinhole) or per unit (weak)
  Eigen::Vector2d principal_px = Eigen::Vector2d::Zero();  // (cx, cy), 0-based pixels

  bool operator==(const Camera& o) const { return model == o.model && focal_px == o.focal_px && principal_px == o.principal_px; }
};

}  // namespace avateer::schema
