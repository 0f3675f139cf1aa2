// bench_track: live facial tracking on the real face video, side by side with dlib, in one pass.
//
//   bench_track [--video FILE] [--frames N] [--model MODEL] [--sweep] [--stride K] [--full-level0]
//               [--iterations N]
//
// Every frame of the video (default ../shared/data/video/fgnet_talking_face/franck.mp4, 4800
// frames) goes, in the same pass, through
//   1. avateer, dense model: FaceTracker with an avateer dense model (1,386 landmarks of the
//      default template) trained at start-up on ../shared/data/faces68 with its mirrors (or MODEL);
//   2. avateer, embedded default: FaceTracker with dlib's 68 points densified by the template fit;
//   3. dlib per frame, the peer: dlib's HOG detector and its 68-point predictor on every frame
//      (the largest face), each timed.
// For 1 and 2 it reports the frames with a face, losses and re-detections, the fit time per frame
// (mean, p99: the landmark fit, and densifying for 2; detection apart) and the head-pose and
// weight solve time, and the jitter of the 68 correspondence points before and after the One Euro
// filter (track_metrics.h: RMS second difference, % of the inter-ocular distance), with the lag
// the filter costs: the mean and p99 over frames of the mean distance between the filtered and the
// raw points, % IOD. For 3: frames found, jitter, detect and predict times. Then ratios against
// dlib's predict time, and the mean distance of each tracker's raw 68 points to dlib's on the frames
// where both have a face (% IOD of dlib's points). Case 1 searches as avateer-track does
// (tracker::live_search_options(): stride 4, 3 iterations per level); --stride K and
// --full-level0 set its SearchOptions::search_stride and full_level0, --iterations N its
// max_iterations (asm_core/search.h; --stride 1 --iterations 8 is the library's default search). --sweep also replays case 1's and 2's raw trajectories through other filter
// settings (jitter and lag per setting).
// Times are CPU-bound and noisy on a shared machine: compare the ratios of the same run.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <unistd.h>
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

namespace fs = std::filesystem;
using namespace avateer;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

fs::path shared_data_root() {
  if (const char* env = std::getenv("AVATEER_SHARED_DATA")) return env;
  return AVATEER_DEFAULT_SHARED_DATA;
}

// Case 1's model: trained on faces68 (densified by the default template) with mirrors.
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

// The 68 raw and filtered points of one tracker over the run.
struct Run {
  std::string label;
  std::optional<tracker::FaceTracker> tracker;
  tracker::JitterMeter raw, filtered;
  std::vector<double> lag;   // per frame with a face: mean |filtered - raw| / IOD, %
  std::vector<double> solve_ms;
  std::vector<Eigen::MatrixX2d> raw68;   // for --sweep (empty: no face)
  std::vector<std::int64_t> times;
  double to_dlib_sum = 0;   // sum over frames of the mean |raw - dlib| / IOD, %
  long long to_dlib_frames = 0;
};

Eigen::MatrixX2d at68(const Eigen::MatrixX2d& dense, const std::vector<int>& map) {
  Eigen::MatrixX2d p(68, 2);
  for (int k = 0; k < 68; ++k) p.row(k) = dense.row(map[static_cast<std::size_t>(k)]);
  return p;
}

Status step(Run& r, const tracker::Frame& f, const std::vector<int>& map) {
  auto face = r.tracker->step(f);
  if (!face) return face.error();
  r.times.push_back(f.capture_time_ns);
  if (!face->found) {
    r.raw.add({});
    r.filtered.add({});
    r.raw68.emplace_back();
    return Ok{};
  }
  const Eigen::MatrixX2d raw = at68(face->raw, map);
  r.raw.add(raw);
  r.filtered.add(face->points68);
  r.raw68.push_back(raw);
  const double iod = tracker::inter_ocular_px(raw);
  r.lag.push_back(100.0 * (face->points68 - raw).rowwise().norm().mean() / iod);
  r.solve_ms.push_back(face->solve_ms);
  return Ok{};
}

// Adds the mean distance of r's last raw 68 points to dlib's (% of dlib's IOD).
void compare_to_dlib(Run& r, const Eigen::MatrixX2d& dlib68) {
  if (r.raw68.empty() || r.raw68.back().rows() != 68 || dlib68.rows() != 68) return;
  r.to_dlib_sum += 100.0 * (r.raw68.back() - dlib68).rowwise().norm().mean() / tracker::inter_ocular_px(dlib68);
  ++r.to_dlib_frames;
}

void report(const Run& r, double predict_ms) {
  const tracker::TrackerStats& s = r.tracker->stats();
  const tracker::TimeSummary fit = tracker::summarize_times(s.fit_ms);
  const tracker::TimeSummary solve = tracker::summarize_times(r.solve_ms);
  const tracker::TimeSummary lag = tracker::summarize_times(r.lag);
  std::printf("%-26s %lld/%lld frames with a face, %lld losses, %lld re-detections, %lld without a face\n", r.label.c_str(),
              static_cast<long long>(s.found), static_cast<long long>(s.frames), static_cast<long long>(s.losses),
              static_cast<long long>(s.redetections), static_cast<long long>(s.not_found));
  std::printf("%-26s fit %.2f ms mean, %.2f ms p99 (%.2fx dlib predict); pose + weights %.2f ms mean\n", "", fit.mean_ms, fit.p99_ms,
              fit.mean_ms / predict_ms, solve.mean_ms);
  std::printf("%-26s jitter %.3f%% raw, %.3f%% filtered; filter lag %.3f%% mean, %.3f%% p99 of IOD\n", "", r.raw.jitter_percent(),
              r.filtered.jitter_percent(), lag.mean_ms, lag.p99_ms);
  std::printf("%-26s mean distance of the raw 68 points to dlib's %.3f%% of IOD (%lld frames)\n", "",
              r.to_dlib_frames > 0 ? r.to_dlib_sum / static_cast<double>(r.to_dlib_frames) : 0.0, r.to_dlib_frames);
}

void sweep(const Run& r) {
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

}  // namespace

int main(int argc, char** argv) {
  fs::path video = shared_data_root() / "video/fgnet_talking_face/franck.mp4";
  fs::path model;
  long long max_frames = 0;
  bool do_sweep = false;
  asm_core::SearchOptions search = tracker::live_search_options();   // what avateer-track uses
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--video" && i + 1 < argc) video = argv[++i];
    else if (a == "--frames" && i + 1 < argc) max_frames = std::atoll(argv[++i]);
    else if (a == "--model" && i + 1 < argc) model = argv[++i];
    else if (a == "--sweep") do_sweep = true;
    else if (a == "--stride" && i + 1 < argc) search.search_stride = std::atoi(argv[++i]);
    else if (a == "--full-level0") search.full_level0 = true;
    else if (a == "--iterations" && i + 1 < argc) search.max_iterations = std::atoi(argv[++i]);
    else {
      std::cerr << "usage: bench_track [--video FILE] [--frames N] [--model MODEL] [--sweep] [--stride K] [--full-level0] [--iterations N]\n";
      return 2;
    }
  }
  if (!fs::is_regular_file(video) || !fs::is_directory(shared_data_root() / "faces68")) {
    std::cout << "bench_track: skipped, shared data missing: " << video.string() << " or " << (shared_data_root() / "faces68").string() << "\n";
    return 0;
  }
  const face::FaceTemplate tmpl = face::generate_default_template();
  auto fail = [](const Error& e) {
    std::cerr << "bench_track: " << e.message() << "\n";
    return 1;
  };
  const bool trained_here = model.empty();
  if (trained_here) {
    const auto t0 = std::chrono::steady_clock::now();
    auto trained = train_dense_model(tmpl, shared_data_root() / "faces68", fs::temp_directory_path() / ("bench_track_" + std::to_string(::getpid()) + ".avtm"));
    if (!trained) return fail(trained.error());
    model = *trained;
    std::printf("bench_track: dense model trained on faces68 (+ mirrors) in %.1f s\n", ms_since(t0) / 1000);
  }
  auto asm_source = tracker::asm_landmark_source(model, search);
  auto dlib_source = tracker::dlib_landmark_source();
  if (!asm_source) return fail(asm_source.error());
  if (!dlib_source) return fail(dlib_source.error());
  Run dense{"avateer dense model", {}, {}, {}, {}, {}, {}, {}};
  Run embedded{"avateer embedded default", {}, {}, {}, {}, {}, {}, {}};
  auto t1 = tracker::FaceTracker::create(std::move(asm_source).value(), tmpl);
  auto t2 = tracker::FaceTracker::create(std::move(dlib_source).value(), tmpl);
  if (!t1) return fail(t1.error());
  if (!t2) return fail(t2.error());
  dense.tracker.emplace(std::move(t1).value());
  embedded.tracker.emplace(std::move(t2).value());
  if (trained_here) fs::remove(model);   // only the model this run trained

  bench::DlibDetector detector;
  auto predictor = bench::DlibShapePredictor::load("/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
  if (!predictor) return fail(predictor.error());
  tracker::JitterMeter dlib_jitter;
  std::vector<double> detect_ms, predict_ms;
  long long dlib_found = 0;

  tracker::SourceSpec spec;
  spec.kind = tracker::SourceSpec::Kind::kVideo;
  spec.path = video;
  auto frames = tracker::FrameSource::open(spec);
  if (!frames) return fail(frames.error());
  const std::vector<int> map(tmpl.manifest.ibug68.begin(), tmpl.manifest.ibug68.end());
  long long n = 0;
  const auto start = std::chrono::steady_clock::now();
  while (max_frames <= 0 || n < max_frames) {
    auto next = frames->next();
    if (!next) return fail(next.error());
    if (!*next) break;
    const tracker::Frame& f = **next;
    if (Status s = step(dense, f, map); !s) return fail(s.error());
    if (Status s = step(embedded, f, map); !s) return fail(s.error());
    auto t0 = std::chrono::steady_clock::now();
    const std::vector<cv::Rect> boxes = detector.detect(f.image);
    detect_ms.push_back(ms_since(t0));
    if (boxes.empty()) {
      dlib_jitter.add({});
    } else {
      t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixX2d dlib68 = predictor->predict(f.image, boxes.front());
      predict_ms.push_back(ms_since(t0));
      dlib_jitter.add(dlib68);
      compare_to_dlib(dense, dlib68);
      compare_to_dlib(embedded, dlib68);
      ++dlib_found;
    }
    if (++n % 500 == 0) std::fprintf(stderr, "bench_track: %lld frames\n", n);
  }
  const double seconds = ms_since(start) / 1000;
  const tracker::TimeSummary det = tracker::summarize_times(detect_ms), pred = tracker::summarize_times(predict_ms);
  std::printf("bench_track: %s, %lld frames in %.0f s (all three, one core)\n", video.filename().string().c_str(), n, seconds);
  report(dense, pred.mean_ms);
  report(embedded, pred.mean_ms);
  std::printf("%-26s %lld/%lld frames found; jitter %.3f%%; detect %.2f ms mean (p99 %.2f), predict %.2f ms mean (p99 %.2f)\n",
              "dlib per frame (peer)", dlib_found, n, dlib_jitter.jitter_percent(), det.mean_ms, det.p99_ms, pred.mean_ms, pred.p99_ms);
  if (do_sweep) {
    sweep(dense);
    sweep(embedded);
  }
  return 0;
}
