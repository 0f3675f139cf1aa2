// avateer/tracker/track_metrics.h — how steady and how fast a tracker is: jitter and time figures
// over a run (bench_track, avateer-track's summary, tests).
//
// Jitter is the RMS of the second difference of the landmark trajectories, as a percentage of the
// inter-ocular distance (IOD, outer eye corners 36 and 45 of the 68 points):
//     d_t,i = p_t+1,i - 2 p_t,i + p_t-1,i        for every frame t whose neighbours t-1 and t+1
//                                                 also have a face, and every point i,
//     jitter = 100 * sqrt(mean over t, i of |d_t,i|^2 / IOD_t^2).
// A face at rest gives its noise; steady motion gives 0 (constant velocity has no second
// difference); so a filter that lowers jitter without lag keeps motion and removes noise.
//
//   JitterMeter j;  for (...) j.add(found ? points68 : Eigen::MatrixX2d());
//   double pct = j.jitter_percent();
//
// Thread safety: one thread's. Pure arithmetic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace avateer::tracker {

class JitterMeter {
 public:
  // The next frame's 68 x 2 points; an empty matrix for a frame without a face.
  void add(const Eigen::MatrixX2d& points68);
  double jitter_percent() const;  // NaN until a frame has both neighbours
  std::int64_t triples() const { return triples_; }

 private:
  Eigen::MatrixX2d a_, b_;  // the two frames before (empty: none)
  double sum_ = 0;
  std::int64_t count_ = 0, triples_ = 0;
};

// Summary of per-frame times (ms): mean and the 99th percentile (nearest rank). Empty: zeros.
struct TimeSummary {
  double mean_ms = 0, p99_ms = 0, max_ms = 0;
  std::size_t count = 0;
};
TimeSummary summarize_times(std::vector<double> times_ms);

}  // namespace avateer::tracker
