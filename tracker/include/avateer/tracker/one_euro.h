// avateer/tracker/one_euro.h — the One Euro filter (Casiez, Roussel & Vogel, CHI 2012) over time,
// for each landmark of a tracked face: a still face must not jitter, a moving one must not lag.
//
// The filter. For samples x_t at times t (seconds), with period T = t - t_prev:
//     dx_t  = (x_t - x^_{t-1}) / T,          dx^_t = dx^_{t-1} + a(d_cutoff) (dx_t - dx^_{t-1})
//     f_c   = min_cutoff + beta |dx^_t|,     x^_t  = x^_{t-1} + a(f_c) (x_t - x^_{t-1})
//     a(f)  = 1 / (1 + tau / T),  tau = 1 / (2 pi f)
// A slow signal gets the low cutoff min_cutoff (much smoothing, no jitter); a fast one raises the
// cutoff by beta times its speed (little smoothing, little lag). The first sample passes through.
//
// Landmarks (LandmarkFilter). Each landmark is one filter over its 2D position: its speed |dx^| is
// the norm of its filtered 2D velocity, and x and y share the one alpha. Speeds are measured in
// face sizes per second — the velocity in pixels divided by `scale_px` (the tracker passes the
// inter-ocular distance) — so that beta means the same for a small face and a large one; the
// positions themselves are filtered in pixels.
//
// Parameters (OneEuroParams): min_cutoff_hz > 0, beta >= 0, derivative_cutoff_hz > 0. A time that
// does not advance (T <= 0) keeps the previous output (a repeated frame changes nothing).
//
//   LandmarkFilter f({.min_cutoff_hz = 1.0, .beta = 2.0});
//   Eigen::MatrixX2d smooth = f.filter(raw, frame.capture_time_ns, inter_ocular_px);
//   f.reset();                       // after a loss: the next sample passes through
//
// Thread safety: a filter is one thread's. Pure arithmetic, nothing is printed.
// Tests: tests/tracker/one_euro_test.cpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "avateer/data_schema/result.h"

namespace avateer::tracker {

struct OneEuroParams {
  double min_cutoff_hz = 1.0;         // the cutoff of a still face
  double beta = 0.0;                  // cutoff increase per (face size / s) of speed (LandmarkFilter) or per unit / s
  double derivative_cutoff_hz = 1.0;  // the cutoff of the speed estimate
};

// Fails (kInvalid) naming the field when a value is out of range or not finite.
Status validate(const OneEuroParams& p);

// The smoothing factor a(f) for a period of `period_s` seconds.
double one_euro_alpha(double cutoff_hz, double period_s);

// One scalar signal.
class OneEuroFilter {
 public:
  explicit OneEuroFilter(const OneEuroParams& params = {}) : params_(params) {}
  double filter(double x, double time_s);
  void reset() { started_ = false; }

 private:
  OneEuroParams params_;
  bool started_ = false;
  double x_ = 0, dx_ = 0, t_ = 0;
};

// N landmarks (N x 2 pixels).
class LandmarkFilter {
 public:
  explicit LandmarkFilter(const OneEuroParams& params = {}) : params_(params) {}
  // The filtered landmarks. A change of N resets the filter. scale_px > 0 (else speeds are in px).
  Eigen::MatrixX2d filter(const Eigen::MatrixX2d& points, std::int64_t time_ns, double scale_px);
  void reset() { started_ = false; }
  const OneEuroParams& params() const { return params_; }

 private:
  OneEuroParams params_;
  bool started_ = false;
  std::int64_t t_ns_ = 0;
  Eigen::MatrixX2d x_, dx_;
};

// The same filters applied to a face in two parts (an option of the tracker): the head's 2D
// similarity (translation, rotation and scale, fitted from a reference shape, the first sample
// after a reset, onto each sample) and the face's own motion in the reference frame (each
// landmark's position once the similarity is undone). The similarity is filtered as two points
// (where it puts the reference's centroid; and its linear part a, b times the reference's RMS
// radius, in pixels) with
// `rigid`, the landmarks with `local`; the output is the filtered similarity applied to the
// filtered local shape. Head motion then need not be smoothed as hard as the per-point noise.
class StabilisedLandmarkFilter {
 public:
  StabilisedLandmarkFilter(const OneEuroParams& rigid, const OneEuroParams& local) : rigid_(rigid), local_(local) {}
  Eigen::MatrixX2d filter(const Eigen::MatrixX2d& points, std::int64_t time_ns, double scale_px);
  void reset() { started_ = false; }

 private:
  LandmarkFilter rigid_, local_;
  bool started_ = false;
  Eigen::MatrixX2d reference_;
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  double radius_ = 1;
};

}  // namespace avateer::tracker
