// bench_dlib_peer: dlib, the peer our 68-point tracker is measured against, on real photos with
// iBUG 68-point ground truth (../shared/data/faces68 by default: 21 photos).
//
//   bench_dlib_peer [benchmark flags]     times, per face and over all faces of faces68:
//       dlib_hog/<image>          the HOG detector on the image as it is (ms per image)
//       dlib_hog_2x/<image>       the 2x retry, for the images whose face the first pass missed
//       dlib_300w_predict/<image> the 300-W predictor given the detector's box (predict only)
//       dlib_300w_predict/all     every found face once per iteration; per_face = CPU s per face
//   bench_dlib_peer [--data DIR...] [--folds 5] [--seed 1] [--threads 0] [--out DIR]
//       no benchmarks: dlib's trainer in k-fold cross-validation (default 5 folds) and the 300-W
//       model's reference figures (dlib_peer_folds.h), printed, and with --out written as JSON
//       (summaries and per-face results, as avateer-eval --faces-json) and a CED plot. --data
//       takes what avateer-eval takes (folders, dlib XML, manifests; e.g.
//       ../shared/data/faces68-large), default faces68; the folds are avateer-eval's for the same
//       data, K and seed (trainer::assign_face_folds). Either flag selects this mode.
//   bench_dlib_peer --data DIR... --test DIR... [--threads N] [--out DIR]
//       no benchmarks: dlib's trainer on all of --data (+ mirrors), scored on --test beside the
//       300-W model (e.g. trained on faces68-large, tested on faces68).
//
// The default data folder is $AVATEER_SHARED_DATA/faces68, or the build's AVATEER_SHARED_DATA;
// without it the program says so and exits 0. The 300-W model is
// /usr/share/dlib/shape_predictor_68_face_landmarks.dat (libdlib-data), or $AVATEER_DLIB_PREDICTOR.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <string>

#include "dlib_peer_faces.h"
#include "dlib_peer_folds.h"
#include "shared_data.h"

namespace {

using namespace avateer::bench;

std::filesystem::path predictor_path() {
  if (const char* env = std::getenv("AVATEER_DLIB_PREDICTOR"); env && *env) return env;
  return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

// Our own flags, removed from argv before Google Benchmark sees the rest.
struct Args {
  bool folds_mode = false;
  FoldsRun run;
  std::vector<std::filesystem::path> data, test;
  bool ok = true;
};

Args parse_args(int& argc, char** argv) {
  Args a;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const bool has_value = i + 1 < argc;
    if (flag == "--data" && has_value) {
      a.folds_mode = true;
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) a.data.push_back(argv[++i]);
      if (a.data.empty()) {
        std::cerr << "bench_dlib_peer: --data needs at least one folder or file\n";
        a.ok = false;
      }
    } else if (flag == "--test" && has_value) {
      a.folds_mode = true;
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) a.test.push_back(argv[++i]);
    } else if (flag == "--folds" && has_value) {
      a.folds_mode = true;
      a.run.folds = std::atoi(argv[++i]);
      if (a.run.folds < 2) {
        std::cerr << "bench_dlib_peer: --folds needs a number >= 2, found " << argv[i] << "\n";
        a.ok = false;
      }
    } else if (flag == "--seed" && has_value) {
      a.run.seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (flag == "--threads" && has_value) {
      a.run.threads = std::atoi(argv[++i]);
    } else if (flag == "--out" && has_value) {
      a.run.out = argv[++i];
    } else if (flag == "--data" || flag == "--folds" || flag == "--seed" || flag == "--threads" || flag == "--out") {
      std::cerr << "bench_dlib_peer: " << flag << " needs a value\n";
      a.ok = false;
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  return a;
}

void register_benchmarks(std::vector<Face>& faces, const DlibShapePredictor& sp) {
  for (Face& f : faces) {
    Face* face = &f;
    benchmark::RegisterBenchmark(("dlib_hog/" + f.name).c_str(), [face](benchmark::State& state) {
      DlibDetector det;
      for (auto _ : state) benchmark::DoNotOptimize(det.detect(face->bgr));
      state.counters["pixels"] = static_cast<double>(face->bgr.total());
    })->Unit(benchmark::kMillisecond);
    if (f.box_from_2x || !f.box) {
      benchmark::RegisterBenchmark(("dlib_hog_2x/" + f.name).c_str(), [face](benchmark::State& state) {
        DlibDetector det;
        cv::Mat big;
        for (auto _ : state) {
          cv::resize(face->bgr, big, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
          benchmark::DoNotOptimize(det.detect(big));
        }
        state.counters["pixels"] = static_cast<double>(big.total());
      })->Unit(benchmark::kMillisecond);
    }
  }
  std::vector<const Face*> found;
  for (const Face& f : faces) {
    if (!f.box) continue;
    found.push_back(&f);
    const Face* face = &f;
    benchmark::RegisterBenchmark(("dlib_300w_predict/" + f.name).c_str(), [face, sp](benchmark::State& state) {
      for (auto _ : state) benchmark::DoNotOptimize(sp.predict(face->bgr, *face->box));
      state.counters["box_px"] = face->box->width;
    })->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("dlib_300w_predict/all", [found, sp](benchmark::State& state) {
    for (auto _ : state) {
      for (const Face* f : found) benchmark::DoNotOptimize(sp.predict(f->bgr, *f->box));
    }
    // CPU seconds per face (printed with an SI prefix, e.g. 1.9m = 1.9 ms).
    state.counters["per_face"] =
        benchmark::Counter(static_cast<double>(found.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  })->Unit(benchmark::kMillisecond);
}

}  // namespace

int main(int argc, char** argv) {
  Args args = parse_args(argc, argv);
  if (!args.ok) return 2;
  if (args.data.empty()) {
    const std::filesystem::path root = shared_data_root() / "faces68";
    if (!std::filesystem::is_directory(root)) {
      std::cout << "bench_dlib_peer: skipped, shared data missing: " << root.string()
                << " (set AVATEER_SHARED_DATA to the folder that holds faces68/)\n";
      return 0;
    }
    args.data = {root};
  } else {
    args.run.data_label.clear();
    for (const auto& d : args.data) args.run.data_label += (args.run.data_label.empty() ? "" : " + ") + d.filename().string();
  }
  avateer::Result<LoadedFaces> loaded = load_faces(args.data);
  if (!loaded) {
    std::cerr << loaded.error().message() << "\n";
    return 1;
  }
  for (const avateer::Error& e : loaded->problems) std::cerr << "bad input, left out: " << e.message() << "\n";
  std::vector<Face>& faces = loaded->faces;
  DlibDetector detector;
  int found = 0, found_2x = 0;
  for (Face& f : faces) {
    detect_face(detector, f);
    found += f.box.has_value();
    found_2x += f.box_from_2x;
  }
  std::cout << args.run.data_label << ": " << faces.size() << " faces (" << loaded->problems.size()
            << " files or faces left out as bad input), dlib HOG found " << found << " (" << found_2x << " of them only at 2x)\n";

  if (args.folds_mode) {
    args.run.predictor_300w = predictor_path();
    if (!args.test.empty()) {
      avateer::Result<LoadedFaces> test = load_faces(args.test);
      if (!test) {
        std::cerr << test.error().message() << "\n";
        return 1;
      }
      for (Face& f : test->faces) detect_face(detector, f);
      return run_train_test(*loaded, *test, args.run);
    }
    return run_folds(*loaded, args.run);
  }
  avateer::Result<DlibShapePredictor> sp = DlibShapePredictor::load(predictor_path());
  if (!sp) {
    std::cerr << sp.error().message() << "\n";
    return 1;
  }
  register_benchmarks(faces, *sp);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
