// bench_track's table, summary and JSON (track_bench_report.h).
#include "track_bench_report.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>

#include "avateer/data_schema/files.h"
#include "avateer/tracker/track_metrics.h"

namespace avateer::bench {

double CaseFigures::fit_mean_ms() const {
  return fit_ms.empty() ? NAN : std::accumulate(fit_ms.begin(), fit_ms.end(), 0.0) / static_cast<double>(fit_ms.size());
}

namespace {

void append(std::vector<double>& to, const std::vector<double>& from) { to.insert(to.end(), from.begin(), from.end()); }

// sqrt(sum j^2 t / sum t): the jitter of all the triples together.
struct JitterPool {
  double sum = 0;
  long long triples = 0;
  void add(double jitter, long long t) {
    if (t > 0 && std::isfinite(jitter)) {
      sum += jitter * jitter * static_cast<double>(t);
      triples += t;
    }
  }
  double value() const { return triples > 0 ? std::sqrt(sum / static_cast<double>(triples)) : NAN; }
};

const char* verdict(bool ok) { return ok ? "yes" : "NO"; }

// "  -" for a figure that does not apply (NaN).
std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json to_json(const CaseFigures& c) {
  const tracker::TimeSummary fit = tracker::summarize_times(c.fit_ms);
  nlohmann::json j{{"clip", c.clip},
                   {"case", c.label},
                   {"frames", c.frames},
                   {"frames_with_face", c.found},
                   {"frames_without_face", c.not_found},
                   {"jitter_raw_percent_iod", number(c.jitter_raw)},
                   {"seconds", c.seconds}};
  if (c.is_dlib) {
    const tracker::TimeSummary det = tracker::summarize_times(c.detect_ms);
    j["detect_ms_mean"] = det.mean_ms;
    j["detect_ms_p99"] = det.p99_ms;
    j["predict_ms_mean"] = fit.mean_ms;
    j["predict_ms_p99"] = fit.p99_ms;
    return j;
  }
  const tracker::TimeSummary solve = tracker::summarize_times(c.solve_ms), lag = tracker::summarize_times(c.lag);
  j["losses"] = c.losses;
  j["redetections"] = c.redetections;
  j["fit_ms_mean"] = number(c.fit_mean_ms());
  j["fit_ms_p99"] = fit.p99_ms;
  j["dlib_predict_ms_mean"] = c.predict_mean_ms;
  j["fit_over_dlib_predict"] = number(c.fit_ratio());
  j["pose_weights_ms_mean"] = solve.mean_ms;
  j["jitter_filtered_percent_iod"] = number(c.jitter_filtered);
  j["filter_lag_percent_iod_mean"] = lag.mean_ms;
  j["filter_lag_percent_iod_p99"] = lag.p99_ms;
  j["to_dlib_percent_iod"] = number(c.to_dlib_percent());
  j["to_dlib_frames"] = c.to_dlib_frames;
  return j;
}

// The row of `label` on the clip named kNoLossClip, if that clip was run.
const CaseFigures* no_loss_row(const std::vector<std::vector<CaseFigures>>& clips, const std::string& label) {
  for (const auto& clip : clips) {
    for (const CaseFigures& c : clip) {
      if (c.clip == kNoLossClip && c.label == label) return &c;
    }
  }
  return nullptr;
}

struct Targets {
  bool fit = false, to_dlib = false, jitter = false;
  const CaseFigures* franck = nullptr;  // null: franck.mp4 not run
  bool franck_ok() const { return franck != nullptr && franck->found == franck->frames; }
};

Targets check(const CaseFigures& s, const std::vector<std::vector<CaseFigures>>& clips) {
  Targets t;
  t.fit = s.fit_ratio() <= kTargetFitRatio;
  t.to_dlib = s.to_dlib_percent() <= kTargetToDlibPercent;
  t.jitter = s.jitter_filtered <= kTargetJitterPercent;
  t.franck = no_loss_row(clips, s.label);
  return t;
}

}  // namespace

std::vector<CaseFigures> pool_over_clips(const std::vector<std::vector<CaseFigures>>& clips) {
  std::vector<CaseFigures> out;
  if (clips.empty()) return out;
  // Every case's ratio is to dlib's predict pooled per predict over all the clips: its own row's fit_ms.
  double predict_sum = 0;
  long long predict_n = 0;
  for (const auto& clip : clips) {
    for (const CaseFigures& d : clip) {
      if (!d.is_dlib) continue;
      predict_sum += std::accumulate(d.fit_ms.begin(), d.fit_ms.end(), 0.0);
      predict_n += static_cast<long long>(d.fit_ms.size());
    }
  }
  const double predict_mean_ms = predict_n > 0 ? predict_sum / static_cast<double>(predict_n) : 0;
  for (std::size_t k = 0; k < clips.front().size(); ++k) {
    CaseFigures s;
    s.clip = "all clips";
    s.label = clips.front()[k].label;
    s.is_dlib = clips.front()[k].is_dlib;
    JitterPool raw, filtered;
    for (const auto& clip : clips) {
      const CaseFigures& c = clip[k];
      s.frames += c.frames;
      s.found += c.found;
      s.losses += c.losses;
      s.redetections += c.redetections;
      s.not_found += c.not_found;
      append(s.fit_ms, c.fit_ms);
      append(s.detect_ms, c.detect_ms);
      append(s.solve_ms, c.solve_ms);
      append(s.lag, c.lag);
      raw.add(c.jitter_raw, c.triples_raw);
      filtered.add(c.jitter_filtered, c.triples_filtered);
      s.to_dlib_sum += c.to_dlib_sum;
      s.to_dlib_frames += c.to_dlib_frames;
      s.seconds += c.seconds;
    }
    s.jitter_raw = raw.value();
    s.triples_raw = raw.triples;
    s.jitter_filtered = filtered.value();
    s.triples_filtered = filtered.triples;
    s.predict_mean_ms = predict_mean_ms;
    out.push_back(std::move(s));
  }
  return out;
}

void print_table_header() {
  std::printf("%-11s %-18s %11s %10s %17s %8s %7s %7s %6s %7s\n", "clip", "case", "face/frames", "loss/redet", "fit ms mean(p99)", "xpredict",
              "jit raw", "jit flt", "lag", "to dlib");
}

void print_row(const CaseFigures& c) {
  const tracker::TimeSummary fit = tracker::summarize_times(c.fit_ms);
  char faces[32], losses[32], time[48];
  std::snprintf(faces, sizeof faces, "%lld/%lld", c.found, c.frames);
  if (c.is_dlib) {
    std::snprintf(losses, sizeof losses, "-");
    std::snprintf(time, sizeof time, "%.2f (%.2f)", fit.mean_ms, fit.p99_ms);
  } else {
    std::snprintf(losses, sizeof losses, "%lld/%lld", c.losses, c.redetections);
    std::snprintf(time, sizeof time, "%.2f (%.2f)", c.fit_mean_ms(), fit.p99_ms);
  }
  const tracker::TimeSummary lag = tracker::summarize_times(c.lag);
  std::printf("%-11s %-18s %11s %10s %17s %8s %7s %7s %6s %7s\n", c.clip.c_str(), c.label.c_str(), faces, losses, time,
              c.is_dlib ? "1" : fmt("%.2fx", c.fit_ratio()).c_str(), fmt("%.3f", c.jitter_raw).c_str(),
              c.is_dlib ? "-" : fmt("%.3f", c.jitter_filtered).c_str(), c.is_dlib ? "-" : fmt("%.2f", lag.mean_ms).c_str(),
              c.is_dlib ? "0" : fmt("%.2f", c.to_dlib_percent()).c_str());
}

void print_summary(const std::vector<CaseFigures>& summary, const std::vector<std::vector<CaseFigures>>& clips) {
  std::printf("\nsummary over %zu clip(s), per case (pooled over every frame):\n", clips.size());
  for (const CaseFigures& s : summary) print_row(s);
  for (const CaseFigures& s : summary) {
    if (s.is_dlib) {
      const tracker::TimeSummary det = tracker::summarize_times(s.detect_ms);
      std::printf("%-18s detect %.2f ms mean (p99 %.2f), predict %.2f ms mean\n", s.label.c_str(), det.mean_ms, det.p99_ms, s.fit_mean_ms());
    }
  }
  std::printf(
      "\ntargets (printed against, not used by the measurement): fit <= %.0fx dlib predict, distance to dlib <= %.0f%% IOD,"
      " filtered jitter <= %.1f%% IOD, every frame of %s with a face\n",
      kTargetFitRatio, kTargetToDlibPercent, kTargetJitterPercent, kNoLossClip);
  for (const CaseFigures& s : summary) {
    if (s.is_dlib) continue;
    const Targets t = check(s, clips);
    std::printf("%-18s fit %sx: %s; to dlib %s%%: %s; filtered jitter %s%%: %s; %s: %s\n", s.label.c_str(), fmt("%.2f", s.fit_ratio()).c_str(),
                verdict(t.fit), fmt("%.2f", s.to_dlib_percent()).c_str(), verdict(t.to_dlib), fmt("%.3f", s.jitter_filtered).c_str(),
                verdict(t.jitter), kNoLossClip,
                t.franck == nullptr ? "not run"
                : t.franck_ok()     ? "every frame with a face"
                                    : (std::to_string(t.franck->frames - t.franck->found) + " frames without a face: NO").c_str());
  }
}

Status write_json(const std::filesystem::path& path, const std::vector<std::pair<std::string, std::string>>& settings,
                  const std::vector<std::vector<CaseFigures>>& clips, const std::vector<CaseFigures>& summary) {
  nlohmann::json j;
  j["settings"] = nlohmann::json::object();
  for (const auto& [k, v] : settings) j["settings"][k] = v;
  j["clips"] = nlohmann::json::array();
  for (const auto& clip : clips) {
    nlohmann::json cases = nlohmann::json::array();
    for (const CaseFigures& c : clip) cases.push_back(to_json(c));
    j["clips"].push_back({{"clip", clip.empty() ? std::string() : clip.front().clip}, {"cases", cases}});
  }
  j["summary"] = nlohmann::json::array();
  j["targets"] = {{"fit_over_dlib_predict_max", kTargetFitRatio},
                  {"to_dlib_percent_iod_max", kTargetToDlibPercent},
                  {"jitter_filtered_percent_iod_max", kTargetJitterPercent},
                  {"every_frame_with_face_on", kNoLossClip}};
  for (const CaseFigures& s : summary) {
    nlohmann::json c = to_json(s);
    if (!s.is_dlib) {
      const Targets t = check(s, clips);
      c["meets"] = {{"fit", t.fit}, {"to_dlib", t.to_dlib}, {"jitter_filtered", t.jitter}};
      c["meets"]["every_frame_with_face_on_franck"] = t.franck == nullptr ? nlohmann::json(nullptr) : nlohmann::json(t.franck_ok());
    }
    j["summary"].push_back(std::move(c));
  }
  return schema::write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace avateer::bench
