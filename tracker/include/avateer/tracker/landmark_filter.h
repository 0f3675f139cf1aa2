// avateer/tracker/landmark_filter.h — the One Euro filter (numerics/one_euro.h; Casiez, Roussel &
// Vogel, CHI 2012) over time, for each landmark of a tracked face: a still face must not jitter, a
// moving one must not lag.
//
// Landmarks (LandmarkFilter). Each landmark is one filter over its 2D position: its speed |dx^| is
// the norm of its filtered 2D velocity, and x and y share the one alpha. Speeds are measured in
// face sizes per second — the velocity in pixels divided by `scale_px` (the tracker passes the
// inter-ocular distance) — so that beta means the same for a small face and a large one; the
// positions themselves are filtered in pixels.
//
// Parameters (numerics::OneEuroParams, checked by numerics::validate): min_cutoff_hz > 0,
// beta >= 0 (per face size per second), derivative_cutoff_hz > 0. A time that does not advance
// keeps the previous output (a repeated frame changes nothing).
//
//   LandmarkFilter f({.min_cutoff_hz = 1.0, .beta = 2.0});
//   Eigen::MatrixX2d smooth = f.filter(raw, frame.capture_time_ns, inter_ocular_px);
//   f.reset();                       // after a loss: the next sample passes through
//
// Thread safety: a filter is one thread's. Pure arithmetic, nothing is printed.
// Tests: tests/tracker/landmark_filter_test.cpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "avateer/numerics/one_euro.h"

namespace avateer::tracker {

// N landmarks (N x 2 pixels).
class LandmarkFilter {
 public:
  explicit LandmarkFilter(const numerics::OneEuroParams& params = {}) : params_(params) {}
  // The filtered landmarks. A change of N resets the filter. scale_px > 0 (else speeds are in px).
  Eigen::MatrixX2d filter(const Eigen::MatrixX2d& points, std::int64_t time_ns, double scale_px);
  void reset() { started_ = false; }
  const numerics::OneEuroParams& params() const { return params_; }

 private:
  numerics::OneEuroParams params_;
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
  StabilisedLandmarkFilter(const numerics::OneEuroParams& rigid, const numerics::OneEuroParams& local) : rigid_(rigid), local_(local) {}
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
