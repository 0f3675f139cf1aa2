// The One Euro filter (one_euro.h).
#include "avateer/tracker/one_euro.h"

#include <cmath>
#include <numbers>

#include "avateer/blendshapes/reconstruct_face.h"

namespace avateer::tracker {

Status validate(const OneEuroParams& p) {
  auto bad = [](const char* field, const char* what) { return Error(ErrorKind::kInvalid, "one euro filter", field, what); };
  if (!(p.min_cutoff_hz > 0) || !std::isfinite(p.min_cutoff_hz)) return bad("min_cutoff_hz", "expected a finite value > 0");
  if (!(p.beta >= 0) || !std::isfinite(p.beta)) return bad("beta", "expected a finite value >= 0");
  if (!(p.derivative_cutoff_hz > 0) || !std::isfinite(p.derivative_cutoff_hz)) return bad("derivative_cutoff_hz", "expected a finite value > 0");
  return Ok{};
}

double one_euro_alpha(double cutoff_hz, double period_s) {
  const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
  return 1.0 / (1.0 + tau / period_s);
}

double OneEuroFilter::filter(double x, double time_s) {
  if (!started_) {
    started_ = true;
    x_ = x;
    dx_ = 0;
    t_ = time_s;
    return x_;
  }
  const double period = time_s - t_;
  if (!(period > 0)) return x_;
  t_ = time_s;
  const double dx = (x - x_) / period;
  dx_ += one_euro_alpha(params_.derivative_cutoff_hz, period) * (dx - dx_);
  const double cutoff = params_.min_cutoff_hz + params_.beta * std::abs(dx_);
  x_ += one_euro_alpha(cutoff, period) * (x - x_);
  return x_;
}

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
  const double a_d = one_euro_alpha(params_.derivative_cutoff_hz, period);
  const double inv_scale = scale_px > 0 && std::isfinite(scale_px) ? 1.0 / scale_px : 1.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::RowVector2d dx = (points.row(i) - x_.row(i)) / period;
    dx_.row(i) += a_d * (dx - dx_.row(i));
    const double cutoff = params_.min_cutoff_hz + params_.beta * dx_.row(i).norm() * inv_scale;
    x_.row(i) += one_euro_alpha(cutoff, period) * (points.row(i) - x_.row(i));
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
  auto sim = face::fit_similarity_2d(reference_, points);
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
  face::Similarity2d out;
  out.a = r(1, 0) / radius_;
  out.b = r(1, 1) / radius_;
  out.t = r.row(0).transpose() - out.linear() * centre_;
  return out.apply(l);
}

}  // namespace avateer::tracker
