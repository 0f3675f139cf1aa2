// avateer/numerics/one_euro.h — the One Euro filter (Casiez, Roussel & Vogel, CHI 2012): a
// low-pass whose cutoff rises with the signal's speed, so that a still signal does not jitter and
// a moving one does not lag. The one implementation behind the tracker's landmark filters
// (tracker/landmark_filter.h) and the retargeter's rotation filter (avatar-runtime retarget.h).
//
// For a sample x at a time step dt (seconds) after the previous output x^ and speed estimate dx^:
//     dx    = (x - x^) / dt,                dx^' = a(d_cutoff) dx + (1 - a(d_cutoff)) dx^
//     f_c   = min_cutoff + beta |dx^'| k,   x^'  = a(f_c) x + (1 - a(f_c)) x^
//     a(f)  = 2 pi f dt / (2 pi f dt + 1)  ( = 1 / (1 + tau / dt),  tau = 1 / (2 pi f) )
// |.| is the absolute value of a scalar signal and the Euclidean norm of a vector one (a 2D
// landmark, a quaternion's four coefficients); k ("speed_scale", 1 by default) turns the speed into
// the units beta is given in (the tracker: face sizes per second). The first sample passes through.
//
// The pieces: OneEuroTimeStep (a step's constants, computed once per frame and shared by every
// signal filtered at that step), one_euro_update (one step of one signal, for any scalar type and
// any fixed-size Eigen vector; it returns the new output and leaves storing it to the caller, who
// may renormalise it first) and OneEuroFilter (a scalar signal over time, the reference).
//
//   OneEuroFilter f({.min_cutoff_hz = 1.0, .beta = 0.5});
//   double smooth = f.filter(raw, time_s);
//
// Thread safety: value types and pure functions; a filter is one thread's. Nothing is printed.
// Tests: tests/numerics/one_euro_test.cpp.
#pragma once

#include <cmath>
#include <numbers>
#include <type_traits>

#include "avateer/data_schema/result.h"

namespace avateer::numerics {

struct OneEuroParams {
  double min_cutoff_hz = 1.0;         // the cutoff of a still signal
  double beta = 0.0;                  // cutoff increase per unit of speed (units / s, times speed_scale)
  double derivative_cutoff_hz = 1.0;  // the cutoff of the speed estimate
};

// Fails (kInvalid, "one euro filter") naming the field when a value is out of range or not finite:
// min_cutoff_hz > 0, beta >= 0, derivative_cutoff_hz > 0.
Status validate(const OneEuroParams& p);

// The constants of one time step dt > 0 (seconds), in the signal's scalar type T.
template <class T>
struct OneEuroTimeStep {
  T dt = T(1) / T(30);
  T inv_dt = T(30);
  T two_pi_dt = 0;
  T alpha_derivative = 0;  // a(derivative_cutoff)
};

// a(f) for the step whose 2 pi dt is `two_pi_dt`.
template <class T>
T one_euro_alpha(T two_pi_dt, T cutoff_hz) {
  const T x = two_pi_dt * cutoff_hz;
  return x / (x + T(1));
}

template <class T>
OneEuroTimeStep<T> one_euro_time_step(T dt, T derivative_cutoff_hz) {
  OneEuroTimeStep<T> s;
  s.dt = dt;
  s.inv_dt = T(1) / dt;
  s.two_pi_dt = T(2) * std::numbers::pi_v<T> * dt;
  s.alpha_derivative = one_euro_alpha(s.two_pi_dt, derivative_cutoff_hz);
  return s;
}

// One step for the sample x, given the previous output `value`: updates the speed estimate
// `derivative` in place and returns the new output. V is T itself or a fixed-size Eigen vector of T.
template <class V, class T>
V one_euro_update(const V& x, const V& value, V& derivative, const OneEuroTimeStep<T>& step, T min_cutoff, T beta, T speed_scale = T(1)) {
  const V rate = (x - value) * step.inv_dt;
  derivative = step.alpha_derivative * rate + (T(1) - step.alpha_derivative) * derivative;
  T speed;
  if constexpr (std::is_arithmetic_v<V>) {
    speed = std::abs(derivative);
  } else {
    speed = derivative.norm();
  }
  const T a = one_euro_alpha(step.two_pi_dt, min_cutoff + beta * (speed * speed_scale));
  return a * x + (T(1) - a) * value;
}

// A scalar signal over time. A time that does not advance keeps the previous output.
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

}  // namespace avateer::numerics
