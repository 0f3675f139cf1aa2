// avateer/tracker/sparse_to_dense.h — dense landmarks from a sparse 68-point source: the face
// template fitted to the 68 points (blendshapes/fit_annotation.h), its vertices projected.
//
// This is how the embedded default (dlib's 68 points, landmark_source.h) gives one landmark per
// template vertex, as a dense avateer model does by itself.
// - A cold fit (the first frame, after a loss) runs fit_annotation's stages in full: the pose, then
//   the expression and anthropometric shapes together, and keeps the anthropometric weights as the
//   person's identity.
// - A warm fit (every other frame) starts at the previous frame's pose and weights, solves the
//   pose with the expressions only (no pose-only stage), and holds the identity.
// Both land the 68 correspondence vertices exactly on the points (the thin-plate landing), so the
// dense shape's 68 points are the source's. The camera is a pinhole of focal max(W, H) px at the
// image centre (fit_annotation.h's default).
//
//   SparseToDense densify(tmpl);                  // tmpl must outlive it
//   Result<DenseFit> d = densify.fit(points68, frame.cols, frame.rows);   // warm after the first
//   densify.reset();                              // after a loss: the next fit is cold
//
// Failure: fit_annotation's (kInvalid, the field named). Thread safety: one thread's. Nothing is
// printed.
#pragma once

#include <Eigen/Core>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"

namespace avateer::tracker {

struct DenseFit {
  Eigen::MatrixX2d landmarks;  // N x 2 pixels: the posed template's vertices
  schema::Pose pose;           // template -> camera, fit_sparse's
  schema::Camera camera;
  face::Weights weights;  // expression and anthropometric weights of the fit
  double fit_rms_px = 0;  // RMS at the 68 points before the landing
  bool cold = false;      // this fit started from scratch
};

class SparseToDense {
 public:
  explicit SparseToDense(const face::FaceTemplate& t, int warm_iterations = 10) : t_(&t), warm_iterations_(warm_iterations) {}
  Result<DenseFit> fit(const Eigen::MatrixX2d& points68, int width, int height);
  void reset() { has_previous_ = false; }

 private:
  const face::FaceTemplate* t_;
  int warm_iterations_;
  bool has_previous_ = false;
  int width_ = 0, height_ = 0;
  schema::Pose pose_;
  face::Weights weights_;
};

}  // namespace avateer::tracker
