// bench_asm: the fit time per face of our 68-point and dense (default template, 1,386 landmarks)
// Active Shape Models against dlib's 300-W predictor, on the same faces68 photos in the same run,
// one core, reported as ratios.
//
//   bench_asm [--stride K] [benchmark flags]
//     asm68_fit/all, asm_dense_fit/all      Searcher::fit from the face box (region, pyramid, search)
//     asm68_track/all, asm_dense_track/all  Searcher::fit_from the previous shape (tracking mode)
//     asm_dense_track_sK/all, ..._sK_full0  the same with SearchOptions::search_stride = K (default
//                                           3), and with full_level0 too (search.h)
//     dlib_300w_predict/all                 dlib's predict given its box (predict only)
//   each over the faces that both detectors found; per_face = CPU seconds per face.
// Then a table of medians over 5 passes and the ratios to dlib (this machine's noise is large;
// ratios from one run are what to compare).
//
//   bench_asm --train-synthetic [IMAGES [LANDMARKS]]
//     no benchmarks: times train() on IMAGES (default 1000) synthetic 256 x 256 faces of
//     LANDMARKS (default 500) points (a jittered ellipse grid drawn as dots on noise), no flips,
//     box placement from shape bounds, with the profile search (the 60 s target).
//
// The models are trained at start-up on all 21 photos with their mirrors (speed, not accuracy:
// accuracy is measured by cross-validation, avateer-eval --folds). The tracking start is the
// photo's own full-search result, as the previous frame's shape would be. After the table: for each
// dense tracking variant, the mean iterations per level and the mean distance of its 68 points
// to the truth and to the stride-1 tracking result, % IOD (in-sample: a consistency check).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "avateer/asm_core/landmarker.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "dlib_peer.h"
#include "dlib_peer_faces.h"
#include "shared_data.h"

namespace {

using namespace avateer;
namespace fs = std::filesystem;

using bench::shared_data_root;

struct Case {
  cv::Mat image;
  asm_core::FaceBox box;      // our model's detector's box (dlib HOG by default, asm_core/detect.h) matched to the truth
  cv::Rect dlib_box;          // dlib's HOG box
  Eigen::MatrixX2d previous;  // tracking start (per model)
  Eigen::MatrixX2d previous_dense;
  Eigen::MatrixX2d truth68;
};

struct Models {
  std::unique_ptr<asm_core::Landmarker> m68, dense;
};

Result<asm_core::AsmModel> train_model(const std::vector<trainer::LabelledFace>& faces, const trainer::DenseTables* tables) {
  auto samples = trainer::read_samples(faces);
  if (!samples) return samples.error();
  trainer::TrainOptions o;
  o.flip = true;
  o.clamp_sigmas = 1.5;
  o.shrinkage = 0.5;
  if (tables) trainer::use_dense_tables(*tables, o);
  return trainer::train(*samples, o);
}

template <class F>
double median_ms_per_face(const std::vector<Case>& cases, F&& f) {
  std::vector<double> passes;
  for (int pass = 0; pass < 5; ++pass) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const Case& c : cases) f(c);
    passes.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / cases.size());
  }
  std::sort(passes.begin(), passes.end());
  return passes[2];
}

// The synthetic training run of --train-synthetic.
int train_synthetic(int images, int landmarks) {
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0.0, 1.5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int rows = std::max(1, static_cast<int>(std::sqrt(landmarks / 1.3)));
  Eigen::MatrixX2d base(landmarks, 2);
  for (int i = 0; i < landmarks; ++i) {
    const int r = i % rows, k = i / rows, cols = (landmarks + rows - 1) / rows;
    const double a = 6.2831853 * k / cols, rad = 0.3 + 0.7 * (r + 1) / rows;
    base.row(i) << rad * std::cos(a), 1.25 * rad * std::sin(a);
  }
  std::vector<trainer::TrainingSample> samples;
  samples.reserve(static_cast<std::size_t>(images));
  for (int n = 0; n < images; ++n) {
    cv::Mat img(256, 256, CV_8UC1);
    cv::randn(img, 128, 20);
    const double scale = 70 * (1 + 0.1 * u(rng)), angle = 0.1 * u(rng);
    const Eigen::Vector2d centre(128 + 8 * u(rng), 128 + 8 * u(rng));
    Eigen::MatrixX2d shape(landmarks, 2);
    for (int i = 0; i < landmarks; ++i) {
      const Eigen::Vector2d p = base.row(i).transpose() * scale;
      shape.row(i) << centre.x() + std::cos(angle) * p.x() - std::sin(angle) * p.y() + jitter(rng),
          centre.y() + std::sin(angle) * p.x() + std::cos(angle) * p.y() + jitter(rng);
      cv::circle(img, cv::Point2d(shape(i, 0), shape(i, 1)), 1, cv::Scalar(230), -1);
    }
    samples.push_back({img, shape});
  }
  trainer::TrainOptions o;
  o.search = trainer::SearchKind::kProfiles;  // the profile trainer's scaling (bench_train_scale times the cascade)
  o.flip = false;
  o.detector_cascade.clear();  // box placement from shape bounds
  o.landmarks.mirror.resize(static_cast<std::size_t>(landmarks));
  for (int i = 0; i < landmarks; ++i) o.landmarks.mirror[static_cast<std::size_t>(i)] = i;
  o.landmarks.neighbours.assign(static_cast<std::size_t>(landmarks), {-1, -1});
  o.landmarks.model_normals.resize(landmarks, 2);
  for (int i = 0; i < landmarks; ++i) o.landmarks.model_normals.row(i) = base.row(i).normalized();
  o.landmarks.weights = Eigen::VectorXd::Ones(landmarks);
  o.ibug68.clear();
  const auto t0 = std::chrono::steady_clock::now();
  auto model = trainer::train(samples, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!model) {
    std::cerr << "bench_asm: " << model.error().message() << "\n";
    return 1;
  }
  std::cout << "bench_asm --train-synthetic: " << images << " images x " << landmarks << " landmarks trained in " << std::fixed
            << std::setprecision(1) << seconds << " s (" << model->shape.mode_count() << " modes, " << model->levels.size()
            << " levels; target <= 60 s)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--train-synthetic") {
    return train_synthetic(argc >= 3 ? std::atoi(argv[2]) : 1000, argc >= 4 ? std::atoi(argv[3]) : 500);
  }
  int stride = 3;
  if (argc >= 3 && std::string(argv[1]) == "--stride") {
    stride = std::atoi(argv[2]);
    for (int i = 3; i < argc; ++i) argv[i - 2] = argv[i];
    argc -= 2;
  }
  const fs::path root = shared_data_root() / "faces68";
  if (!fs::is_directory(root)) {
    std::cout << "bench_asm: skipped, shared data missing: " << root.string() << "\n";
    return 0;
  }
  const face::FaceTemplate tmpl = face::generate_default_template();
  auto faces68 = trainer::load_labelled_faces({root});
  trainer::DataOptions dense_options;
  dense_options.template_ = &tmpl;
  auto faces_dense = trainer::load_labelled_faces({root}, dense_options);
  auto tables = trainer::dense_tables(tmpl);
  if (!faces68 || !faces_dense || !tables) {
    std::cerr << "bench_asm: " << (!faces68 ? faces68.error() : !faces_dense ? faces_dense.error() : tables.error()).message() << "\n";
    return 1;
  }
  auto model68 = train_model(*faces68, nullptr);
  auto model_dense = train_model(*faces_dense, &*tables);
  if (!model68 || !model_dense) {
    std::cerr << "bench_asm: " << (!model68 ? model68.error() : model_dense.error()).message() << "\n";
    return 1;
  }
  auto lm68 = asm_core::Landmarker::create(std::move(model68).value());
  auto lm_sub = asm_core::Landmarker::create(*model_dense, {}, {.search_stride = stride});
  auto lm_sub0 = asm_core::Landmarker::create(*model_dense, {}, {.search_stride = stride, .full_level0 = true});
  auto lm_dense = asm_core::Landmarker::create(std::move(model_dense).value());
  if (!lm_sub || !lm_sub0) {
    std::cerr << "bench_asm: " << (!lm_sub ? lm_sub.error() : lm_sub0.error()).message() << "\n";
    return 1;
  }
  auto sp = bench::DlibShapePredictor::load("/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
  if (!lm68 || !lm_dense || !sp) {
    std::cerr << "bench_asm: " << (!lm68 ? lm68.error() : !lm_dense ? lm_dense.error() : sp.error()).message() << "\n";
    return 1;
  }
  bench::DlibDetector dlib_detector;
  std::vector<Case> cases;
  for (const trainer::LabelledFace& f : *faces68) {
    bench::Face df{f.image.string(), f.group, cv::imread(f.image.string(), cv::IMREAD_COLOR), {}, f.truth68, {}, false};
    cv::cvtColor(df.bgr, df.gray, cv::COLOR_BGR2GRAY);
    bench::detect_face(dlib_detector, df);
    auto boxes = lm68->detect(df.bgr);
    if (!boxes || !df.box) continue;
    const auto match = asm_core::match_box(*boxes, f.truth68);
    if (!match) continue;
    Case c{df.bgr, (*boxes)[*match], *df.box, {}, {}, f.truth68};
    auto full = lm68->fit(c.image, c.box);
    auto full_dense = lm_dense->fit(c.image, c.box);
    if (!full || !full_dense) continue;
    c.previous = full->fit.shape;
    c.previous_dense = full_dense->fit.shape;
    cases.push_back(std::move(c));
  }
  std::cout << "bench_asm: " << cases.size() << " of " << faces68->size() << " faces found by both detectors; models: 68 points ("
            << lm68->model().shape.mode_count() << " modes), dense " << lm_dense->model().landmark_count() << " landmarks ("
            << lm_dense->model().shape.mode_count() << " modes)\n";
  if (cases.empty()) return 1;

  asm_core::Landmarker* a = &*lm68;
  asm_core::Landmarker* d = &*lm_dense;
  const bench::DlibShapePredictor* p = &*sp;
  const std::vector<Case>* all = &cases;
  auto per_face = [all](benchmark::State& state) {
    state.counters["per_face"] =
        benchmark::Counter(static_cast<double>(all->size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  };
  const auto fit68 = [a](const Case& c) { benchmark::DoNotOptimize(a->fit(c.image, c.box)); };
  const auto fit_dense = [d](const Case& c) { benchmark::DoNotOptimize(d->fit(c.image, c.box)); };
  const auto track68 = [a](const Case& c) { benchmark::DoNotOptimize(a->track(c.image, c.previous)); };
  const auto track_dense = [d](const Case& c) { benchmark::DoNotOptimize(d->track(c.image, c.previous_dense)); };
  asm_core::Landmarker* ds = &*lm_sub;
  asm_core::Landmarker* ds0 = &*lm_sub0;
  const auto track_sub = [ds](const Case& c) { benchmark::DoNotOptimize(ds->track(c.image, c.previous_dense)); };
  const auto track_sub0 = [ds0](const Case& c) { benchmark::DoNotOptimize(ds0->track(c.image, c.previous_dense)); };
  const std::string sk = "asm_dense_track_s" + std::to_string(stride);
  const auto dlib = [p](const Case& c) { benchmark::DoNotOptimize(p->predict(c.image, c.dlib_box)); };
  const std::vector<std::pair<std::string, std::function<void(const Case&)>>> runs = {
      {"dlib_300w_predict/all", dlib},      {"asm68_fit/all", fit68}, {"asm68_track/all", track68},   {"asm_dense_fit/all", fit_dense},
      {"asm_dense_track/all", track_dense}, {sk + "/all", track_sub}, {sk + "_full0/all", track_sub0}};
  for (const auto& [name, f] : runs) {
    benchmark::RegisterBenchmark(name.c_str(), [all, f, per_face](benchmark::State& state) {
      for (auto _ : state) {
        for (const Case& c : *all) f(c);
      }
      per_face(state);
    })->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  std::cout << "\nmedian of 5 passes over the " << cases.size() << " faces, ms per face, and the ratio to dlib's predict:\n";
  std::vector<double> ms_of;
  for (const auto& run : runs) ms_of.push_back(median_ms_per_face(cases, run.second));
  const double base = ms_of[0];  // dlib
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::string& name = runs[k].first;
    const double ms = ms_of[k];
    std::cout << "  " << std::left << std::setw(24) << name << std::right << std::fixed << std::setprecision(2) << std::setw(8) << ms << " ms   x"
              << std::setprecision(2) << ms / base << "\n";
  }
  std::cout << "\ndense tracking: mean iterations (level 1, level 0); mean distance of the 68 points to the truth and to stride 1, % IOD\n";
  const std::vector<std::pair<std::string, asm_core::Landmarker*>> variants = {{"asm_dense_track", d}, {sk, ds}, {sk + "_full0", ds0}};
  for (const auto& [name, lm] : variants) {
    double it1 = 0, it0 = 0, to_truth = 0, to_full = 0;
    for (const Case& c : cases) {
      auto full = d->track(c.image, c.previous_dense);
      auto f = lm->track(c.image, c.previous_dense);
      if (!f || !full) return 1;
      const double iod = (c.truth68.middleRows(36, 6).colwise().mean() - c.truth68.middleRows(42, 6).colwise().mean()).norm();
      it1 += f->fit.iterations.size() > 1 ? f->fit.iterations[1] : 0;
      it0 += f->fit.iterations[0];
      to_truth += 100 * (f->points68 - c.truth68).rowwise().norm().mean() / iod;
      to_full += 100 * (f->points68 - full->points68).rowwise().norm().mean() / iod;
    }
    const double k = static_cast<double>(cases.size());
    std::cout << "  " << std::left << std::setw(24) << name << std::right << std::setprecision(2) << std::setw(6) << it1 / k << std::setw(6)
              << it0 / k << std::setw(8) << to_truth / k << "%" << std::setw(8) << to_full / k << "%\n";
  }
  return 0;
}
