// avateer/blendshapes/projection.h — posing template points and projecting them into an image.
//
// The conventions are those of data-schema's pose.h, restated here because this file owns the
// maths (tests: tests/blendshapes/projection_test.cpp):
// - template space: right-handed, +X the viewer's right (the face's own left), +Y up, +Z out of the
//   face toward the viewer; units of the template.
// - pose:  c = scale * R * p + t  (template -> camera space; camera at the origin looking down -Z)
// - pinhole:          u = cx + f * c.x / (-c.z),   v = cy - f * c.y / (-c.z)
//   weak perspective: u = cx + f * c.x,            v = cy - f * c.y
//   Image: x right, y DOWN, pixels, 0-based pixel centres. This is the one place where template
//   y-up becomes image y-down. It equals cv::projectPoints with camera axes (x, -y, -z).
//
//   Eigen::MatrixX3d cam = to_camera(vertices, pose);          // N x 3
//   Projection p = project(cam, camera);                       // N x 2 pixels + in-front flags
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/data_schema/pose.h"

namespace avateer::face {

// N x 3 template points -> N x 3 camera-space points.
Eigen::MatrixX3d to_camera(const Eigen::MatrixX3d& points, const schema::Pose& pose);

struct Projection {
  Eigen::MatrixX2d pixels;     // N x 2, image pixels (x right, y down, 0-based)
  std::vector<bool> in_front;  // pinhole: c.z < 0 (in front of the camera); weak perspective: all true
};

// Projects N x 3 camera-space points. A pinhole point at or behind the camera plane (c.z >= 0) gets
// in_front = false and its pixel is still computed from |c.z| (finite, but meaningless).
Projection project(const Eigen::MatrixX3d& camera_points, const schema::Camera& camera);

// to_camera then project.
Projection project(const Eigen::MatrixX3d& points, const schema::Pose& pose, const schema::Camera& camera);

}  // namespace avateer::face
