// JitterMeter and summarize_times (track_metrics.h).
#include "avateer/tracker/track_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "avateer/tracker/face_tracker.h"

namespace avateer::tracker {

void JitterMeter::add(const Eigen::MatrixX2d& p) {
  if (p.rows() == 68 && a_.rows() == 68 && b_.rows() == 68) {
    const double iod = inter_ocular_px(b_);
    if (iod > 0) {
      const Eigen::MatrixX2d d = p - 2 * b_ + a_;
      sum_ += d.squaredNorm() / (iod * iod);
      count_ += 68;
      ++triples_;
    }
  }
  a_ = b_;
  b_ = p.rows() == 68 ? p : Eigen::MatrixX2d();
}

double JitterMeter::jitter_percent() const {
  return count_ > 0 ? 100.0 * std::sqrt(sum_ / static_cast<double>(count_)) : std::numeric_limits<double>::quiet_NaN();
}

TimeSummary summarize_times(std::vector<double> t) {
  TimeSummary s;
  s.count = t.size();
  if (t.empty()) return s;
  std::sort(t.begin(), t.end());
  s.mean_ms = std::accumulate(t.begin(), t.end(), 0.0) / static_cast<double>(t.size());
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(t.size())));
  s.p99_ms = t[std::clamp<std::size_t>(rank, 1, t.size()) - 1];
  s.max_ms = t.back();
  return s;
}

}  // namespace avateer::tracker
