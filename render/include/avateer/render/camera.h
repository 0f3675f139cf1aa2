// avateer/render/camera.h — camera matrices in the OpenGL convention, as Eigen values.
//
// Conventions (the same as gluPerspective / glOrtho / gluLookAt):
//   - Eye (camera) space is right-handed: +X right, +Y up, and the camera looks down -Z.
//   - A projection maps eye space to clip space; after the divide by w, the visible volume is the
//     cube [-1, 1]^3 of normalised device coordinates (NDC) with z = -1 on the near plane and
//     z = +1 on the far plane, and NDC y = +1 at the TOP of the picture (the top row of the
//     image that Device::read_pixels() returns).
//   - Matrices act on column vectors (p_clip = P * V * M * p_model) and are stored column-major,
//     which is both Eigen's default and what GL expects: pass them to DrawParams as they are.
//
//   Eigen::Matrix4f view = look_at({0, 0, 3}, {0, 0, 0}, {0, 1, 0});
//   Eigen::Matrix4f proj = perspective(0.8f, 640.0f / 480.0f, 0.1f, 100.0f);
//   params.mvp = proj * view * model;
//   params.model_view = view * model;
//
// Preconditions are stated per function; violating one is a programmer error that prints the
// offending values and aborts (as Result::value() does): validate user input before calling.
//
// Thread safety: pure functions.
#pragma once

#include <Eigen/Core>

namespace avateer::render {

// Perspective projection (gluPerspective).
//   fovy_radians: full vertical field of view, in (0, pi).
//   aspect: viewport width / height, > 0.
//   z_near, z_far: distances to the clipping planes along -Z, 0 < z_near < z_far.
Eigen::Matrix4f perspective(float fovy_radians, float aspect, float z_near, float z_far);

// Orthographic projection (glOrtho): the box [left, right] x [bottom, top] x [-z_near, -z_far]
// of eye space maps to the NDC cube. Requires left != right, bottom != top, z_near != z_far.
Eigen::Matrix4f orthographic(float left, float right, float bottom, float top, float z_near, float z_far);

// The perspective projection of a pinhole camera given by OpenCV-style intrinsics, so that a
// render lines up pixel for pixel with a photo of width x height pixels:
//   an eye-space point (X, Y, Z), Z < 0, lands at the image pixel (column u, row v) with
//     u = cx + fx * X / -Z,   v = cy - fy * Y / -Z
//   where pixel centres are at integer (u, v), (0, 0) is the centre of the top-left pixel and v
//   grows downward (the avateer image convention; note eye-space +Y is up, so Y and v have
//   opposite signs). The viewport must cover the whole width x height target.
//   fx, fy: focal lengths in pixels, > 0. cx, cy: principal point in pixels.
//   width, height: the image size in pixels, > 0. z_near, z_far as in perspective().
Eigen::Matrix4f perspective_from_intrinsics(float fx, float fy, float cx, float cy, int width, int height, float z_near, float z_far);

// The view matrix of a camera at `eye` looking at `target` with `up` roughly up (gluLookAt): it maps
// world space to eye space, so that eye goes to the origin, target onto the -Z axis and up into
// the upper half of the YZ plane. Requires eye != target and up not parallel to target - eye.
Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up);

}  // namespace avateer::render
