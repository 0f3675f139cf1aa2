// bench_track: live facial tracking on real face videos, side by side with dlib, in one pass per clip.
//
//   bench_track [--model MODEL] [--video FILE]... [--liveportrait] [--frames N] [--json FILE]
//               [--tracking-start-stage K] [--stride K] [--full-level0] [--iterations N] [--sweep]
//
// The clips: every --video in the order given, and with --liveportrait the 10 clips of
// ../shared/data/video/liveportrait_driving/ (d0 ... d20.mp4) at that place; with neither,
// ../shared/data/video/fgnet_talking_face/franck.mp4 (4800 frames). --frames N: at most N frames of
// each clip. Every frame of a clip goes, in the same pass, through
//   1. "model": FaceTracker with an avateer model: MODEL, or without --model a dense model (1,386
//      landmarks of the default template) trained at start-up on ../shared/data/faces68 with its
//      mirrors;
//   2. "embedded default": FaceTracker with dlib's 68 points densified by the template fit;
//   3. "dlib per frame", the peer: dlib's HOG detector and its 68-point predictor on every frame
//      (its first face), each timed.
// Each clip starts fresh trackers (a clip is a new video: the first frame detects).
// One table row per clip and case: frames with a face, losses / re-detections (1, 2), fit time per
// frame (mean, p99: the landmark fit, and densifying for 2; detection apart; for 3 its predict)
// and its ratio to dlib's predict on the same clip, the jitter of the 68 correspondence points
// before and after the One Euro filter (track_metrics.h: RMS second difference, % of the
// inter-ocular distance), the lag the filter costs (the mean over frames of the mean distance
// between the filtered and the raw points, % IOD), and the mean distance of the raw 68 points to
// dlib's on the frames where both have a face (% of dlib's IOD). Then a summary per case over all
// the clips (track_bench_report.h says how each figure is pooled) checked against the issue's
// targets: fit at most 1x dlib's predict, at most 4% IOD from dlib's points, filtered jitter at
// most 0.5% IOD, every frame of franck.mp4 with a face. The targets are printed against; nothing
// in the measurement depends on them. --json FILE writes the same figures.
// Case 1 searches as avateer-track does (tracker::live_search_options()); --tracking-start-stage K
// sets SearchOptions::tracking_start_stage (regression-cascade models: the stages skipped when
// tracking from the previous frame's shape), --stride K and --full-level0 its search_stride and
// full_level0, --iterations N its max_iterations (asm_core/search.h; profile models). --sweep also
// replays case 1's and 2's raw trajectories (all clips) through other filter settings.
// Times are CPU-bound and noisy on a shared machine: compare the ratios of the same run.
#include <unistd.h>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "avateer/asm_core/model_io.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/tracker/face_tracker.h"
#include "avateer/tracker/frame_source.h"
#include "avateer/tracker/track_metrics.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "dlib_peer.h"
#include "shared_data.h"
#include "track_bench_report.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

using bench::shared_data_root;

// Case 1's model without --model: trained on faces68 (densified by the default template) with mirrors.
Result<fs::path> train_dense_model(const face::FaceTemplate& tmpl, const fs::path& faces68, const fs::path& out) {
  trainer::DataOptions d;
  d.template_ = &tmpl;
  auto faces = trainer::load_labelled_faces({faces68}, d);
  if (!faces) return faces.error();
  auto tables = trainer::dense_tables(tmpl);
  if (!tables) return tables.error();
  auto samples = trainer::read_samples(*faces);
  if (!samples) return samples.error();
  trainer::TrainOptions o;
  o.flip = true;
  trainer::use_dense_tables(*tables, o);
  auto model = trainer::train(*samples, o);
  if (!model) return model.error();
  if (Status s = asm_core::write_model(out, *model); !s) return s.error();
  return out;
}

// The liveportrait_driving clips in numeric order (d0, d3, ..., d20).
std::vector<fs::path> liveportrait_clips(const fs::path& dir) {
  std::vector<fs::path> clips;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".mp4") clips.push_back(e.path());
  }
  std::sort(clips.begin(), clips.end(), [](const fs::path& a, const fs::path& b) {
    const std::string x = a.filename().string(), y = b.filename().string();
    return x.size() != y.size() ? x.size() < y.size() : x < y;
  });
  return clips;
}

// A tracker's raw trajectory over all clips, for --sweep (an empty matrix: no face, or a clip's end).
struct Trajectory {
  std::string label;
  std::vector<Eigen::MatrixX2d> raw68;
  std::vector<std::int64_t> times;
};

// One tracker over one clip.
struct Run {
  tracker::FaceTracker tracker;
  bench::CaseFigures fig;
  tracker::JitterMeter raw, filtered;
  Trajectory* trajectory = nullptr;  // its last entry is this frame's raw 68 points (empty: no face)
};

Eigen::MatrixX2d at68(const Eigen::MatrixX2d& dense, const std::vector<int>& map) {
  Eigen::MatrixX2d p(68, 2);
  for (int k = 0; k < 68; ++k) p.row(k) = dense.row(map[static_cast<std::size_t>(k)]);
  return p;
}

Status step(Run& r, const tracker::Frame& f, const std::vector<int>& map) {
  auto face = r.tracker.step(f);
  if (!face) return face.error();
  r.trajectory->times.push_back(f.capture_time_ns);
  if (!face->found) {
    r.raw.add({});
    r.filtered.add({});
    r.trajectory->raw68.emplace_back();
    return Ok{};
  }
  const Eigen::MatrixX2d raw = at68(face->raw, map);
  r.raw.add(raw);
  r.filtered.add(face->points68);
  r.trajectory->raw68.push_back(raw);
  const double iod = tracker::inter_ocular_px(raw);
  r.fig.lag.push_back(100.0 * (face->points68 - raw).rowwise().norm().mean() / iod);
  r.fig.solve_ms.push_back(face->solve_ms);
  return Ok{};
}

// Adds the mean distance of r's raw 68 points of this frame to dlib's (% of dlib's IOD).
void compare_to_dlib(Run& r, const Eigen::MatrixX2d& dlib68) {
  const Eigen::MatrixX2d& raw68 = r.trajectory->raw68.back();
  if (raw68.rows() != 68 || dlib68.rows() != 68) return;
  r.fig.to_dlib_sum += 100.0 * (raw68 - dlib68).rowwise().norm().mean() / tracker::inter_ocular_px(dlib68);
  ++r.fig.to_dlib_frames;
}

void finish(Run& r, double predict_mean_ms, double seconds) {
  const tracker::TrackerStats& s = r.tracker.stats();
  r.fig.frames = s.frames;
  r.fig.found = s.found;
  r.fig.losses = s.losses;
  r.fig.redetections = s.redetections;
  r.fig.not_found = s.not_found;
  r.fig.fit_ms = s.fit_ms;
  r.fig.jitter_raw = r.raw.jitter_percent();
  r.fig.triples_raw = r.raw.triples();
  r.fig.jitter_filtered = r.filtered.jitter_percent();
  r.fig.triples_filtered = r.filtered.triples();
  r.fig.predict_mean_ms = predict_mean_ms;
  r.fig.seconds = seconds;
  r.trajectory->raw68.emplace_back();  // the clip's end: no triple, the sweep's filter resets
  r.trajectory->times.push_back(0);
}

// What every clip shares.
struct Setup {
  const face::FaceTemplate* tmpl = nullptr;
  fs::path model;
  asm_core::SearchOptions search;
  std::vector<int> map;  // the template's 68 vertices
  bench::DlibDetector* detector = nullptr;
  const bench::DlibShapePredictor* predictor = nullptr;
  long long max_frames = 0;
};

Result<Run> make_run(const Setup& setup, bool model, const std::string& clip, Trajectory& trajectory) {
  auto source = model ? tracker::asm_landmark_source(setup.model, setup.search) : tracker::dlib_landmark_source();
  if (!source) return source.error();
  auto t = tracker::FaceTracker::create(std::move(source).value(), *setup.tmpl);
  if (!t) return t.error();
  Run r{std::move(t).value(), {}, {}, {}, &trajectory};
  r.fig.clip = clip;
  r.fig.label = model ? "model" : "embedded default";
  return r;
}

// One clip through the three cases: its rows (model, embedded default, dlib).
Result<std::vector<bench::CaseFigures>> run_clip(const fs::path& video, const Setup& setup, Trajectory& model_track, Trajectory& embedded_track) {
  const std::string clip = video.filename().string();
  auto dense = make_run(setup, true, clip, model_track);
  if (!dense) return dense.error();
  auto embedded = make_run(setup, false, clip, embedded_track);
  if (!embedded) return embedded.error();
  bench::CaseFigures dlib;
  dlib.clip = clip;
  dlib.label = "dlib per frame";
  dlib.is_dlib = true;
  tracker::JitterMeter dlib_jitter;

  tracker::SourceSpec spec;
  spec.kind = tracker::SourceSpec::Kind::kVideo;
  spec.path = video;
  auto frames = tracker::FrameSource::open(spec);
  if (!frames) return frames.error();
  long long n = 0;
  const auto start = std::chrono::steady_clock::now();
  while (setup.max_frames <= 0 || n < setup.max_frames) {
    auto next = frames->next();
    if (!next) return next.error();
    if (!*next) break;
    const tracker::Frame& f = **next;
    if (Status s = step(*dense, f, setup.map); !s) return s.error();
    if (Status s = step(*embedded, f, setup.map); !s) return s.error();
    auto t0 = std::chrono::steady_clock::now();
    const std::vector<cv::Rect> boxes = setup.detector->detect(f.image);
    dlib.detect_ms.push_back(ms_since(t0));
    if (boxes.empty()) {
      dlib_jitter.add({});
    } else {
      t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixX2d dlib68 = setup.predictor->predict(f.image, boxes.front());
      dlib.fit_ms.push_back(ms_since(t0));
      dlib_jitter.add(dlib68);
      compare_to_dlib(*dense, dlib68);
      compare_to_dlib(*embedded, dlib68);
      ++dlib.found;
    }
    if (++n % 500 == 0) std::fprintf(stderr, "bench_track: %s: %lld frames\n", clip.c_str(), n);
  }
  const double seconds = ms_since(start) / 1000;
  dlib.frames = n;
  dlib.not_found = n - dlib.found;
  dlib.jitter_raw = dlib_jitter.jitter_percent();
  dlib.triples_raw = dlib_jitter.triples();
  dlib.predict_mean_ms = dlib.fit_mean_ms();
  dlib.seconds = seconds;
  const double predict = std::isfinite(dlib.predict_mean_ms) ? dlib.predict_mean_ms : 0;
  finish(*dense, predict, seconds);
  finish(*embedded, predict, seconds);
  return std::vector<bench::CaseFigures>{std::move(dense->fig), std::move(embedded->fig), std::move(dlib)};
}

void sweep(const Trajectory& r) {
  std::printf("sweep %s (min_cutoff_hz, beta, d_cutoff_hz): jitter %%, lag mean %%, lag p99 %%\n", r.label.c_str());
  for (double mc : {0.3, 0.5, 1.0, 1.5, 2.0}) {
    for (double beta : {0.0, 1.0, 2.0, 4.0, 8.0, 16.0}) {
      tracker::LandmarkFilter filter({.min_cutoff_hz = mc, .beta = beta, .derivative_cutoff_hz = 1.0});
      tracker::JitterMeter j;
      std::vector<double> lag;
      for (std::size_t i = 0; i < r.raw68.size(); ++i) {
        if (r.raw68[i].rows() != 68) {
          filter.reset();
          j.add({});
          continue;
        }
        const double iod = tracker::inter_ocular_px(r.raw68[i]);
        const Eigen::MatrixX2d f = filter.filter(r.raw68[i], r.times[i], iod);
        j.add(f);
        lag.push_back(100.0 * (f - r.raw68[i]).rowwise().norm().mean() / iod);
      }
      const auto l = tracker::summarize_times(lag);
      std::printf("  %.1f %4.1f 1.0: %.3f %.3f %.3f\n", mc, beta, j.jitter_percent(), l.mean_ms, l.p99_ms);
    }
  }
}

constexpr const char* kUsage =
    "usage: bench_track [--model MODEL] [--video FILE]... [--liveportrait] [--frames N] [--json FILE]\n"
    "                   [--tracking-start-stage K] [--stride K] [--full-level0] [--iterations N] [--sweep]\n";

}  // namespace

int main(int argc, char** argv) {
  const fs::path franck = shared_data_root() / "video/fgnet_talking_face/franck.mp4";
  const fs::path liveportrait = shared_data_root() / "video/liveportrait_driving";
  std::vector<fs::path> videos;
  fs::path model, json;
  bool do_sweep = false, any_clip = false;
  Setup setup;
  setup.search = tracker::live_search_options();  // what avateer-track uses
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--video" && has_value) {
      const fs::path v = argv[++i];
      if (!fs::is_regular_file(v)) {
        std::cerr << "bench_track: --video " << v.string() << ": no such file\n";
        return 1;
      }
      videos.push_back(v);
      any_clip = true;
    } else if (a == "--liveportrait") {
      const std::vector<fs::path> clips = liveportrait_clips(liveportrait);
      if (clips.empty()) {
        std::cout << "bench_track: skipped, shared data missing: " << liveportrait.string() << " (no .mp4 in it)\n";
        return 0;
      }
      videos.insert(videos.end(), clips.begin(), clips.end());
      any_clip = true;
    } else if (a == "--frames" && has_value)
      setup.max_frames = std::atoll(argv[++i]);
    else if (a == "--model" && has_value)
      model = argv[++i];
    else if (a == "--json" && has_value)
      json = argv[++i];
    else if (a == "--sweep")
      do_sweep = true;
    else if (a == "--tracking-start-stage" && has_value)
      setup.search.tracking_start_stage = std::atoi(argv[++i]);
    else if (a == "--stride" && has_value)
      setup.search.search_stride = std::atoi(argv[++i]);
    else if (a == "--full-level0")
      setup.search.full_level0 = true;
    else if (a == "--iterations" && has_value)
      setup.search.max_iterations = std::atoi(argv[++i]);
    else {
      std::cerr << kUsage;
      return 2;
    }
  }
  if (!any_clip) {
    if (!fs::is_regular_file(franck)) {
      std::cout << "bench_track: skipped, shared data missing: " << franck.string() << "\n";
      return 0;
    }
    videos.push_back(franck);
  }
  const bool trained_here = model.empty();
  if (trained_here && !fs::is_directory(shared_data_root() / "faces68")) {
    std::cout << "bench_track: skipped, shared data missing: " << (shared_data_root() / "faces68").string()
              << " (to train the model; or give --model)\n";
    return 0;
  }
  const face::FaceTemplate tmpl = face::generate_default_template();
  auto fail = [](const Error& e) {
    std::cerr << "bench_track: " << e.message() << "\n";
    return 1;
  };
  const fs::path trained_path = fs::temp_directory_path() / ("bench_track_" + std::to_string(::getpid()) + ".avtm");
  if (trained_here) {
    const auto t0 = std::chrono::steady_clock::now();
    auto trained = train_dense_model(tmpl, shared_data_root() / "faces68", trained_path);
    if (!trained) return fail(trained.error());
    model = *trained;
    std::printf("bench_track: dense model trained on faces68 (+ mirrors) in %.1f s\n", ms_since(t0) / 1000);
  }
  // Only the model this run trained is removed, whatever happens next.
  struct RemoveTrained {
    fs::path path;
    ~RemoveTrained() {
      std::error_code ec;
      if (!path.empty()) fs::remove(path, ec);
    }
  } remove_trained{trained_here ? trained_path : fs::path()};

  bench::DlibDetector detector;
  auto predictor = bench::DlibShapePredictor::load("/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
  if (!predictor) return fail(predictor.error());
  setup.tmpl = &tmpl;
  setup.model = model;
  setup.map.assign(tmpl.manifest.ibug68.begin(), tmpl.manifest.ibug68.end());
  setup.detector = &detector;
  setup.predictor = &*predictor;

  const asm_core::SearchOptions& so = setup.search;
  std::printf("bench_track: model %s%s; search stride %d, iterations %d%s, tracking_start_stage %d; %zu clip(s)%s\n", model.string().c_str(),
              trained_here ? " (trained here on faces68)" : "", so.search_stride, so.max_iterations, so.full_level0 ? ", full level 0" : "",
              so.tracking_start_stage, videos.size(),
              setup.max_frames > 0 ? (", at most " + std::to_string(setup.max_frames) + " frames each").c_str() : "");
  std::printf(
      "(fit: ms per frame, detection apart; xpredict: fit / dlib's predict on the clip; jitter, lag and the distance to dlib's"
      " 68 points in %% of the IOD)\n");
  bench::print_table_header();
  std::fflush(stdout);
  Trajectory model_track{"model", {}, {}}, embedded_track{"embedded default", {}, {}};
  std::vector<std::vector<bench::CaseFigures>> clips;
  for (const fs::path& v : videos) {
    auto rows = run_clip(v, setup, model_track, embedded_track);
    if (!rows) return fail(rows.error());
    for (const bench::CaseFigures& c : *rows) bench::print_row(c);
    std::fflush(stdout);
    clips.push_back(std::move(rows).value());
  }
  const std::vector<bench::CaseFigures> summary = bench::pool_over_clips(clips);
  bench::print_summary(summary, clips);
  double seconds = 0;
  for (const auto& clip : clips) seconds += clip.front().seconds;
  std::printf("bench_track: %zu clip(s) in %.0f s (all three cases, one core)\n", clips.size(), seconds);
  if (!json.empty()) {
    std::vector<std::pair<std::string, std::string>> settings{
        {"model", model.string() + (trained_here ? " (trained at start-up on faces68, removed)" : "")},
        {"search_stride", std::to_string(so.search_stride)},
        {"max_iterations", std::to_string(so.max_iterations)},
        {"full_level0", so.full_level0 ? "true" : "false"},
        {"tracking_start_stage", std::to_string(so.tracking_start_stage)},
        {"max_frames_per_clip", std::to_string(setup.max_frames)}};
    if (Status s = bench::write_json(json, settings, clips, summary); !s) return fail(s.error());
    std::printf("bench_track: wrote %s\n", json.string().c_str());
  }
  if (do_sweep) {
    sweep(model_track);
    sweep(embedded_track);
  }
  return 0;
}
