// bench_train_scale: training our models at the scale of a real dataset, and their fit time
// against dlib's predict in the same run.
//
//   bench_train_scale [--data DIR...] [--test DIR] [--models 68,dense] [--out DIR] [--threads 2]
//
// - --data: the training faces (default $AVATEER_SHARED_DATA/faces68-large: 1,166 faces), trained
//   with their mirrors, avateer-train's defaults (the regression cascade, dlib's HOG detector).
//   "dense" densifies each face's 68 points with the default template (blendshapes/densify.h)
//   first; that time is reported apart.
// - Each training runs in a child process (fork), so its wall time and PEAK MEMORY (the child's
//   maximum resident set, wait4) are its own; a progress bar shows on stderr. The targets:
//   at most 15 minutes and 8 GB each on this 2-core machine.
// - Then, in this process, on every face of --test (default faces68: 21 photos never trained on):
//   each model's fit from its own detector's box matched to the truth, and dlib's 300-W predict
//   from dlib's box, timed over the faces both found (5 passes, median), as ms per face and the
//   ratio to dlib. NME of each on those faces too (dlib's 300-W model trained on these photos:
//   it is no held-out reference).
// The models are written to --out (default /tmp/avateer-train-scale) as <name>.avtm.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../apps/common/progress.h"
#include "avateer/asm_core/landmarker.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/trainer/dense.h"
#include "avateer/trainer/evaluation.h"
#include "avateer/trainer/train.h"
#include "avateer/trainer/training_data.h"
#include "dlib_peer.h"
#include "shared_data.h"

namespace {

using namespace avateer;
namespace fs = std::filesystem;

using bench::shared_data_root;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Args {
  std::vector<fs::path> data;
  fs::path test, out = "/tmp/avateer-train-scale";
  std::vector<std::string> models = {"68", "dense"};
  int threads = 2;
};

// The child: load, (densify,) train, write. Prints its own phases; returns the exit code.
int train_child(const Args& a, const std::string& kind) {
  std::optional<face::FaceTemplate> tmpl;
  std::optional<trainer::DenseTables> tables;
  if (kind == "dense") {
    tmpl = face::generate_default_template();
    auto d = trainer::dense_tables(*tmpl);
    if (!d) return std::cerr << d.error().message() << "\n", 1;
    tables = std::move(d).value();
  }
  const auto t0 = std::chrono::steady_clock::now();
  trainer::DataOptions dopt;
  dopt.template_ = tmpl ? &*tmpl : nullptr;
  apps::ProgressBar load_bar(kind == "dense" ? "densify" : "load");
  dopt.progress = [&](int done, int total) { load_bar.update(done, total); };
  auto data = trainer::load_labelled_data(a.data, dopt);
  load_bar.finish();
  if (!data) return std::cerr << data.error().message() << "\n", 1;
  auto samples = trainer::read_samples(data->faces);
  if (!samples) return std::cerr << samples.error().message() << "\n", 1;
  const double load_s = seconds_since(t0);
  trainer::TrainOptions o;
  o.flip = true;
  o.cascade.threads = a.threads;
  if (tables) trainer::use_dense_tables(*tables, o);
  const auto t1 = std::chrono::steady_clock::now();
  apps::ProgressBar bar("train " + kind);
  auto model = trainer::train(*samples, o, [&](int done, int total) { bar.update(done, total); });
  bar.finish();
  if (!model) return std::cerr << model.error().message() << "\n", 1;
  const double train_s = seconds_since(t1);
  if (Status s = asm_core::write_model(a.out / (kind + ".avtm"), *model); !s) return std::cerr << s.error().message() << "\n", 1;
  std::cout << "model " << kind << ": " << data->faces.size() << " faces + mirrors, " << model->landmark_count() << " landmarks, "
            << model->shape.mode_count() << " modes; " << (kind == "dense" ? "load + densify " : "load ") << std::fixed << std::setprecision(1)
            << load_s << " s, train " << train_s << " s\n";
  return 0;
}

struct Trained {
  std::string kind;
  double wall_s = 0, peak_gb = 0;
  bool ok = false;
};

Trained run_training(const Args& a, const std::string& kind) {
  Trained t{kind};
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    std::cout.flush();
    _exit(train_child(a, kind));
  }
  int status = 0;
  rusage use{};
  if (pid < 0 || wait4(pid, &status, 0, &use) != pid) return t;
  t.wall_s = seconds_since(t0);
  t.peak_gb = static_cast<double>(use.ru_maxrss) / (1024.0 * 1024.0);  // KiB -> GiB
  t.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return t;
}

template <class F>
double median_ms(int faces, F&& pass) {
  std::vector<double> ms;
  for (int p = 0; p < 5; ++p) {
    const auto t0 = std::chrono::steady_clock::now();
    pass();
    ms.push_back(1000 * seconds_since(t0) / std::max(1, faces));
  }
  std::sort(ms.begin(), ms.end());
  return ms[2];
}

int compare_fits(const Args& a, const std::vector<Trained>& trained) {
  auto test = trainer::load_labelled_faces({a.test});
  if (!test) return std::cerr << test.error().message() << "\n", 1;
  auto predictor = bench::DlibShapePredictor::load("/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
  if (!predictor) return std::cerr << predictor.error().message() << "\n", 1;
  bench::DlibDetector dlib_detector;
  std::vector<cv::Mat> images;
  std::vector<cv::Rect> dlib_boxes;
  for (const auto& f : *test) {
    images.push_back(cv::imread(f.image.string(), cv::IMREAD_COLOR));
    std::vector<cv::Rect> found = dlib_detector.detect(images.back());
    cv::Rect best;
    for (const cv::Rect& r : found) {  // the box whose centre is nearest the truth's
      const Eigen::Vector2d c(r.x + 0.5 * r.width, r.y + 0.5 * r.height);
      const Eigen::Vector2d t = f.truth68.colwise().mean().transpose();
      if (best.width == 0 || (c - t).norm() < (Eigen::Vector2d(best.x + 0.5 * best.width, best.y + 0.5 * best.height) - t).norm()) best = r;
    }
    dlib_boxes.push_back(best);
  }
  std::cout << "\nfit time per face on " << a.test.string() << " (" << test->size() << " faces; 5 passes, median):\n";
  for (const Trained& t : trained) {
    if (!t.ok) continue;
    auto model = asm_core::read_model(a.out / (t.kind + ".avtm"));
    if (!model) return std::cerr << model.error().message() << "\n", 1;
    auto lm = asm_core::Landmarker::create(std::move(model).value());
    if (!lm) return std::cerr << lm.error().message() << "\n", 1;
    std::vector<int> both;
    std::vector<asm_core::FaceBox> boxes(test->size());
    for (std::size_t i = 0; i < test->size(); ++i) {
      auto d = lm->detect(images[i]);
      if (!d) continue;
      auto m = asm_core::match_box(*d, (*test)[i].truth68);
      if (m && dlib_boxes[i].width > 0) {
        boxes[i] = (*d)[*m];
        both.push_back(static_cast<int>(i));
      }
    }
    double ours_nme = 0, dlib_nme = 0;
    for (int i : both) {
      auto f = lm->fit(images[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(i)]);
      if (f) ours_nme += trainer::face_error(f->points68, (*test)[static_cast<std::size_t>(i)].truth68)->nme;
      dlib_nme += trainer::face_error(predictor->predict(images[static_cast<std::size_t>(i)], dlib_boxes[static_cast<std::size_t>(i)]),
                                      (*test)[static_cast<std::size_t>(i)].truth68)
                      ->nme;
    }
    const int n = static_cast<int>(both.size());
    const double ours = median_ms(n, [&] {
      for (int i : both) (void)lm->fit(images[static_cast<std::size_t>(i)], boxes[static_cast<std::size_t>(i)]);
    });
    const double dlib = median_ms(n, [&] {
      for (int i : both) (void)predictor->predict(images[static_cast<std::size_t>(i)], dlib_boxes[static_cast<std::size_t>(i)]);
    });
    std::cout << std::fixed << std::setprecision(2) << "  " << std::setw(5) << t.kind << ": " << ours << " ms (NME " << ours_nme / std::max(1, n)
              << "%)   dlib 300-W predict " << dlib << " ms (NME " << dlib_nme / std::max(1, n) << "%, trained on these photos)   ratio "
              << ours / dlib << "x   (" << n << " faces both found)\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const bool v = i + 1 < argc;
    if (f == "--data" && v) {
      a.data.push_back(argv[++i]);
    } else if (f == "--test" && v) {
      a.test = argv[++i];
    } else if (f == "--out" && v) {
      a.out = argv[++i];
    } else if (f == "--threads" && v) {
      a.threads = std::max(1, std::atoi(argv[++i]));
    } else if (f == "--models" && v) {
      a.models.clear();
      std::stringstream ss(argv[++i]);
      for (std::string m; std::getline(ss, m, ',');) a.models.push_back(m);
    } else {
      std::cerr << "usage: bench_train_scale [--data DIR...] [--test DIR] [--models 68,dense] [--out DIR] [--threads N]\n";
      return 2;
    }
  }
  const fs::path root = shared_data_root();
  if (a.data.empty()) a.data.push_back(root / "faces68-large");
  if (a.test.empty()) a.test = root / "faces68";
  for (const fs::path& p : a.data) {
    if (!fs::exists(p)) {
      std::cout << "bench_train_scale: " << p.string() << " is missing; nothing to measure\n";
      return 0;
    }
  }
  std::error_code ec;
  fs::create_directories(a.out, ec);
  std::vector<Trained> trained;
  for (const std::string& kind : a.models) {
    if (kind != "68" && kind != "dense") return std::cerr << "bench_train_scale: unknown model " << kind << "\n", 2;
    trained.push_back(run_training(a, kind));
  }
  std::cout << "\ntraining (each in its own process; targets: <= 15 min, <= 8 GB):\n";
  for (const Trained& t : trained) {
    std::cout << std::fixed << std::setprecision(1) << "  " << std::setw(5) << t.kind << ": " << (t.ok ? "" : "FAILED, ") << t.wall_s / 60
              << " min wall, peak " << std::setprecision(2) << t.peak_gb << " GB\n";
  }
  if (!fs::exists(a.test)) {
    std::cout << "bench_train_scale: " << a.test.string() << " is missing; no fit times\n";
    return 0;
  }
  return compare_fits(a, trained);
}
