// SparseToDense (sparse_to_dense.h): the template fitted to 68 points, cold or warm.
#include "avateer/tracker/sparse_to_dense.h"

#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/blendshapes/fit_sparse.h"

namespace avateer::tracker {

Result<DenseFit> SparseToDense::fit(const Eigen::MatrixX2d& points68, int width, int height) {
  auto points = face::ibug68_points(*t_, points68);
  if (!points) return points.error();
  face::FitAnnotationOptions o;
  const bool warm = has_previous_ && width == width_ && height == height_;
  if (warm) {
    o.initial_pose = pose_;
    o.initial_weights = weights_;
    o.pose_stage = false;
    o.anthropometric = false;  // the identity found by the cold fit is held
    o.max_iterations = warm_iterations_;
  }
  auto f = face::fit_annotation(*t_, *points, width, height, o);
  if (!f) return f.error();
  has_previous_ = true;
  width_ = width;
  height_ = height;
  pose_ = f->face.pose;
  weights_ = f->face.weights;
  DenseFit d;
  d.landmarks = std::move(f->face.landmarks);
  d.pose = pose_;
  d.camera = f->face.camera;
  d.weights = weights_;
  d.fit_rms_px = f->fit_rms_px;
  d.cold = !warm;
  return d;
}

}  // namespace avateer::tracker
