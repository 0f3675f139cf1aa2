// Pose edits of the annotator window: arcball rotation, image-plane translation, scaling and Euler
// fields, each about the face's centre so that the face stays where it is on the photo.
//
// Axes: template and camera space as data_schema/pose.h (+X right, +Y up, +Z toward the viewer);
// window points x right, y down. Euler angles in degrees, R = R_yaw(+Y) * R_pitch(+X) * R_roll(+Z)
// (the same as avateer-template preview).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avateer/data_schema/pose.h"

namespace avateer::annotator::gui {

// Shoemake's arcball: the rotation (camera space) that takes the sphere point under `from` to the
// one under `to`, for a ball of `radius` window pixels centred at `centre`. Window y is down.
Eigen::Quaterniond arcball(const Eigen::Vector2d& centre, double radius, const Eigen::Vector2d& from, const Eigen::Vector2d& to);

// `q` (camera space) applied to the pose about the template point `pivot`, which stays in place.
schema::Pose rotate_about(const schema::Pose& pose, const Eigen::Quaterniond& q, const Eigen::Vector3d& pivot);

// Moves the pose so that `pivot` moves by `delta_px` in the image (x right, y down) at its depth.
schema::Pose translate_in_image(const schema::Pose& pose, const schema::Camera& camera, const Eigen::Vector3d& pivot,
                                const Eigen::Vector2d& delta_px);

// Multiplies the scale by `factor` (> 0) about `pivot`.
schema::Pose scale_about(const schema::Pose& pose, double factor, const Eigen::Vector3d& pivot);

struct Euler {
  double yaw = 0, pitch = 0, roll = 0;  // degrees
};
Euler euler_of(const Eigen::Quaterniond& q);
Eigen::Quaterniond rotation_of(const Euler& e);

}  // namespace avateer::annotator::gui
