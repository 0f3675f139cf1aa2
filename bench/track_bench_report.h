// bench/track_bench_report.h — bench_track's figures: one CaseFigures per clip and case (the
// model, the embedded default, dlib per frame), pooled over clips into a summary per case, printed
// as a table against the targets and written as JSON.
//
// Pooling over clips: frames, faces, losses and re-detections are summed; fit times, lags and
// pose + weights times are pooled per frame (so the mean is over every frame of every clip); the
// jitter is pooled over the second-difference triples (jitter^2 weighted by the triples of each
// clip: the jitter of all the clips' trajectories together, with no triple across two clips); the
// distance to dlib's points over the frames where both had a face. The ratio to dlib's predict is
// the case's mean fit time over dlib's mean predict time, in the same clip (or pooled, the same).
//
// Thread safety: plain data and pure functions; print_* write to stdout.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::bench {

// The targets (printed against, not used by the measurement).
inline constexpr double kTargetFitRatio = 1.0;            // fit time / dlib's predict time, at most
inline constexpr double kTargetToDlibPercent = 4.0;       // mean distance to dlib's points, % IOD, at most
inline constexpr double kTargetJitterPercent = 0.5;       // filtered jitter, % IOD, at most
inline constexpr const char* kNoLossClip = "franck.mp4";  // every frame with a face on it

struct CaseFigures {
  std::string clip;   // file name, or "all clips"
  std::string label;  // "model", "embedded default", "dlib per frame"
  bool is_dlib = false;
  long long frames = 0, found = 0, losses = 0, redetections = 0, not_found = 0;
  std::vector<double> fit_ms;                      // per fit (dlib: its predict), detection apart
  std::vector<double> detect_ms;                   // dlib only: its detector, every frame
  std::vector<double> solve_ms;                    // head pose + weights, per frame with a face (trackers)
  std::vector<double> lag;                         // per frame with a face: mean |filtered - raw| / IOD, % (trackers)
  double jitter_raw = NAN, jitter_filtered = NAN;  // % IOD; NaN: no triple (dlib: no filter)
  long long triples_raw = 0, triples_filtered = 0;
  double to_dlib_sum = 0;  // sum over frames of the mean |raw 68 - dlib 68| / dlib's IOD, %
  long long to_dlib_frames = 0;
  double predict_mean_ms = 0;  // dlib's mean predict time over the same frames (the ratio's peer)
  double seconds = 0;          // wall time of the clip (the three together); summary: summed

  double to_dlib_percent() const { return to_dlib_frames > 0 ? to_dlib_sum / static_cast<double>(to_dlib_frames) : NAN; }
  double fit_mean_ms() const;
  double fit_ratio() const { return predict_mean_ms > 0 ? fit_mean_ms() / predict_mean_ms : NAN; }
};

// The cases of one clip, in order (model, embedded default, dlib), pooled into one per label.
// Requires every clip to list the same labels in the same order.
std::vector<CaseFigures> pool_over_clips(const std::vector<std::vector<CaseFigures>>& clips);

// The table header, one row per case, and the summary with the targets checked (yes / NO).
void print_table_header();
void print_row(const CaseFigures& c);
void print_summary(const std::vector<CaseFigures>& summary, const std::vector<std::vector<CaseFigures>>& clips);

// Everything above as JSON (`settings` copied in as the "settings" object's string values),
// written atomically. Fails (kIo) naming the file.
Status write_json(const std::filesystem::path& path, const std::vector<std::pair<std::string, std::string>>& settings,
                  const std::vector<std::vector<CaseFigures>>& clips, const std::vector<CaseFigures>& summary);

}  // namespace avateer::bench
