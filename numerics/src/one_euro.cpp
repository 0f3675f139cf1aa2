// The One Euro filter (one_euro.h).
#include "avateer/numerics/one_euro.h"

namespace avateer::numerics {

Status validate(const OneEuroParams& p) {
  auto bad = [](const char* field, const char* what) { return Error(ErrorKind::kInvalid, "one euro filter", field, what); };
  if (!(p.min_cutoff_hz > 0) || !std::isfinite(p.min_cutoff_hz)) return bad("min_cutoff_hz", "expected a finite value > 0");
  if (!(p.beta >= 0) || !std::isfinite(p.beta)) return bad("beta", "expected a finite value >= 0");
  if (!(p.derivative_cutoff_hz > 0) || !std::isfinite(p.derivative_cutoff_hz)) return bad("derivative_cutoff_hz", "expected a finite value > 0");
  return Ok{};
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
  x_ = one_euro_update(x, x_, dx_, one_euro_time_step(period, params_.derivative_cutoff_hz), params_.min_cutoff_hz, params_.beta);
  return x_;
}

}  // namespace avateer::numerics
