// avateer/blendshapes/posing.h — a template posed in front of a camera, and which of its vertices
// the camera sees.
//
// The face state is what an annotation stores for one face: pose, camera, blendshape weights and
// per-vertex offsets (data-schema/annotation.h). Posing evaluates the shape (face_template.h),
// moves it into camera space (c = s R p + t) and projects it (projection.h), giving the N 2D
// landmarks of an annotation. No GL is needed: visibility comes from two CPU tests,
//  1. backface: a vertex is hidden when its normal faces away from the camera (the angle between
//     the normal and the direction to the camera is over 90 degrees + `backface_margin_deg`);
//  2. depth: a vertex is hidden when a triangle not touching it covers its projection nearer to
//     the camera, by more than `depth_epsilon` (a fraction of the face's size).
// Both are exact geometric tests on the posed mesh, not a rasterised z-buffer.
//
//   FaceState s; s.pose = ...; s.camera = ...; s.weights = {{"AU26", 0.4}};
//   Result<PosedFace> p = pose_face(tmpl, s);
//   annotation_face.landmarks = p->landmarks; annotation_face.visible = p->visible;
//
// Thread safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/pose.h"

namespace avateer::face {

struct FaceState {
  schema::Pose pose;
  schema::Camera camera;
  Weights weights;
  std::vector<schema::VertexOffset> offsets;
};

struct VisibilityOptions {
  bool backface_test = true;
  bool depth_test = true;
  double backface_margin_deg = 0;  // > 0 keeps vertices a little past the silhouette
  double depth_epsilon = 1e-3;     // fraction of the posed face's bounding-box diagonal
};

struct PosedFace {
  Eigen::MatrixX3d shape;           // N x 3, template space (weights and offsets applied)
  Eigen::MatrixX3d camera_points;   // N x 3, camera space
  Eigen::MatrixX3d camera_normals;  // N x 3, unit vertex normals in camera space (area-weighted)
  Eigen::MatrixX2d landmarks;       // N x 2, image pixels (x right, y down, 0-based)
  std::vector<bool> visible;        // N
};

// Fails when the weights name unknown shapes or an offset is out of range (from evaluate_shape).
Result<PosedFace> pose_face(const FaceTemplate& t, const FaceState& state, const VisibilityOptions& options = {});

// Unit vertex normals of a mesh, area-weighted over its triangles (counter-clockwise = outward).
// A vertex on no triangle gets (0, 0, 0).
Eigen::MatrixX3d vertex_normals(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles);

}  // namespace avateer::face
