// The landmark filters (landmark_filter.h), over numerics' One Euro step.
#include "avateer/tracker/landmark_filter.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "avateer/numerics/similarity_2d.h"

namespace avateer::tracker {

Eigen::MatrixX2d LandmarkFilter::filter(const Eigen::MatrixX2d& points, std::int64_t time_ns, double scale_px) {
  if (!started_ || points.rows() != x_.rows()) {
    started_ = true;
    x_ = points;
    dx_ = Eigen::MatrixX2d::Zero(points.rows(), 2);
    t_ns_ = time_ns;
    return x_;
  }
  if (time_ns <= t_ns_) return x_;
  const double period = static_cast<double>(time_ns - t_ns_) * 1e-9;
  t_ns_ = time_ns;
  const auto step = numerics::one_euro_time_step(period, params_.derivative_cutoff_hz);
  const double inv_scale = scale_px > 0 && std::isfinite(scale_px) ? 1.0 / scale_px : 1.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    Eigen::RowVector2d dx = dx_.row(i);
    const Eigen::RowVector2d x =
        numerics::one_euro_update<Eigen::RowVector2d>(points.row(i), x_.row(i), dx, step, params_.min_cutoff_hz, params_.beta, inv_scale);
    x_.row(i) = x;
    dx_.row(i) = dx;
  }
  return x_;
}

Eigen::MatrixX2d StabilisedLandmarkFilter::filter(const Eigen::MatrixX2d& points, std::int64_t time_ns, double scale_px) {
  if (!started_ || points.rows() != reference_.rows()) {
    started_ = true;
    reference_ = points;
    const Eigen::RowVector2d c = points.colwise().mean();
    centre_ = c.transpose();
    radius_ = std::max(1e-9, std::sqrt((points.rowwise() - c).rowwise().squaredNorm().mean()));
    rigid_.reset();
    local_.reset();
  }
  auto sim = numerics::fit_similarity_2d(reference_, points);
  if (!sim) return points;  // degenerate input: nothing to stabilise
  // The local shape: the sample with the similarity undone (reference frame, pixels).
  const Eigen::Matrix2d inv = sim->linear().inverse();
  const Eigen::MatrixX2d local = ((points.rowwise() - sim->t.transpose()) * inv.transpose());
  // The similarity as two points: where the reference's centroid is in the image (so that a turn
  // or a change of scale does not move it, as it would move the translation about the image
  // origin), and the linear part times the reference's radius.
  const Eigen::Vector2d centre = sim->linear() * centre_ + sim->t;
  Eigen::MatrixX2d rigid(2, 2);
  rigid << centre.x(), centre.y(), sim->a * radius_, sim->b * radius_;
  const Eigen::MatrixX2d r = rigid_.filter(rigid, time_ns, scale_px);
  const double ref_scale = scale_px / std::max(sim->scale(), 1e-9);
  const Eigen::MatrixX2d l = local_.filter(local, time_ns, ref_scale);
  numerics::Similarity2d out;
  out.a = r(1, 0) / radius_;
  out.b = r(1, 1) / radius_;
  out.t = r.row(0).transpose() - out.linear() * centre_;
  return out.apply(l);
}

}  // namespace avateer::tracker
