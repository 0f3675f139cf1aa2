// bench_detect: face detection (asm_core/detect.h), dlib's HOG frontal detector beside OpenCV's
// Haar cascade in the same run, one core.
//
//   bench_detect [--frames N] [benchmark flags]
//     detection time per image, as Google Benchmark cases (per_image: CPU seconds) and then a
//     table of medians and minima over 5 passes (CPU ms) with the ratios to Haar:
//       <detector>/franck_360x288   the first N (default 50) frames of
//                                   ../shared/data/video/fgnet_talking_face/franck.mp4
//       <detector>/<photo>          faces68 photos: lfpw/image_0001.png (412x600: the 2x pass) and
//                                   helen/2086996835_5.jpg (1864x1529: the 1x pass)
//     detectors: dlib (the default rule: 2x when the shorter side < 800 px, else 1x then 2x only
//     when 1x finds nothing), dlib_1x (Upsampling::kNever), dlib_2x (kAlways), haar
//     (haarcascade_frontalface_alt2, its defaults).
//
//   bench_detect --recall [--limit N] [--list]
//     no benchmarks: recall of each detector on ../shared/data/faces68 (21 photos) and on
//     ../shared/data/faces68-large (1,166 crops, each with one annotated face; at most N per set
//     with --limit): a face is found when one of the image's boxes matches its ground truth
//     (asm_core::match_box). Also the mean detection CPU ms per image, and for the dlib rule how
//     many images ran the 2x pass; and the box spread (placement_spread: how consistently the box
//     sits on the face, which sets how far the placed mean shape starts from it). --list names
//     every missed image.
// Times are this thread's CPU time (the machine is shared); compare ratios of the same run.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "avateer/asm_core/detect.h"
#include "avateer/trainer/training_data.h"
#include "shared_data.h"

namespace {

using namespace avateer;
namespace fs = std::filesystem;

using bench::shared_data_root;

struct Variant {
  std::string name;
  asm_core::DetectOptions options;
};

std::vector<Variant> variants() {
  asm_core::DetectOptions rule, once, twice, haar;
  once.upsampling = asm_core::Upsampling::kNever;
  twice.upsampling = asm_core::Upsampling::kAlways;
  haar.kind = asm_core::DetectorKind::kHaarCascade;
  return {{"dlib", rule}, {"haar", haar}, {"dlib_1x", once}, {"dlib_2x", twice}};
}

// This thread's CPU time, ms (the machine is shared: wall time counts other people's work).
double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

struct Tally {
  int found = 0, total = 0, upsampled = 0;
  double ms = 0;
  // Per found face, where the box sits on it: (centroid - box centre) / box width (x, y) and
  // RMS radius / box width, the statistics BoxPlacement learns (detect.h).
  std::vector<Eigen::Vector3d> placement;
};

// The spread of a detector's box on its faces: the standard deviation of (centroid - box centre)
// / box width in x and y, and of log(RMS radius / box width) (a relative scale error). The
// smaller, the closer the placed mean shape starts to the face.
Eigen::Vector3d placement_spread(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : p) {
    const Eigen::Vector3d w(v.x(), v.y(), std::log(v.z()));
    mean += w;
    sq += w.cwiseProduct(w);
  }
  const double n = std::max<double>(1, static_cast<double>(p.size()));
  mean /= n;
  return (sq / n - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
}

// --recall: every detector over one set of labelled faces.
int recall(const std::string& set, const fs::path& root, int limit, bool list) {
  if (!fs::is_directory(root)) {
    std::cout << set << ": skipped, shared data missing: " << root.string() << "\n";
    return 0;
  }
  auto faces = trainer::load_labelled_faces({root});
  if (!faces) {
    std::cerr << "bench_detect: " << faces.error().message() << "\n";
    return 1;
  }
  if (limit > 0 && static_cast<int>(faces->size()) > limit) faces->resize(static_cast<std::size_t>(limit));
  std::vector<Variant> vs = variants();
  std::vector<asm_core::FaceDetector> detectors;
  for (const Variant& v : vs) {
    auto d = asm_core::FaceDetector::load(v.options);
    if (!d) {
      std::cerr << "bench_detect: " << d.error().message() << "\n";
      return 1;
    }
    detectors.push_back(std::move(d).value());
  }
  std::vector<Tally> tally(vs.size());
  for (const trainer::LabelledFace& f : *faces) {
    const cv::Mat image = cv::imread(f.image.string(), cv::IMREAD_COLOR);  // OpenCV decodes; dlib gets a view
    if (image.empty()) {
      std::cerr << "bench_detect: " << f.image.string() << ": cannot be read\n";
      return 1;
    }
    for (std::size_t k = 0; k < vs.size(); ++k) {
      const double t0 = cpu_ms();
      auto boxes = detectors[k].detect(image);
      tally[k].ms += cpu_ms() - t0;
      if (!boxes) {
        std::cerr << "bench_detect: " << f.image.string() << ": " << boxes.error().message() << "\n";
        return 1;
      }
      ++tally[k].total;
      if (const auto m = asm_core::match_box(*boxes, f.truth68)) {
        ++tally[k].found;
        const asm_core::FaceBox& b = (*boxes)[*m];
        const Eigen::RowVector2d c = f.truth68.colwise().mean();
        const double radius = std::sqrt((f.truth68.rowwise() - c).rowwise().squaredNorm().mean());
        tally[k].placement.emplace_back((c.x() - b.centre().x()) / b.width, (c.y() - b.centre().y()) / b.width, radius / b.width);
      } else if (list) {
        std::cout << "  " << vs[k].name << " missed " << f.image.string() << " (" << image.cols << "x" << image.rows << ", " << boxes->size()
                  << " boxes)\n";
      }
      if (detectors[k].last_passes().at_2x) ++tally[k].upsampled;
    }
  }
  std::cout << set << " (" << faces->size() << " faces, " << root.string() << "):\n";
  for (std::size_t k = 0; k < vs.size(); ++k) {
    const Tally& t = tally[k];
    std::cout << "  " << std::left << std::setw(8) << vs[k].name << std::right << std::setw(5) << t.found << " / " << t.total << " found ("
              << std::fixed << std::setprecision(1) << 100.0 * t.found / std::max(1, t.total) << "%), missed " << t.total - t.found << ", "
              << std::setprecision(1) << t.ms / std::max(1, t.total) << " CPU ms per image, 2x pass on " << t.upsampled;
    const Eigen::Vector3d spread = placement_spread(t.placement);
    std::cout << "; box spread x " << std::setprecision(3) << spread.x() << " y " << spread.y() << " scale " << spread.z() << "\n";
  }
  return 0;
}

struct Case {
  std::string name;
  std::vector<cv::Mat> images;
};

}  // namespace

int main(int argc, char** argv) {
  int frames = 50, limit = 0;
  bool do_recall = false, list = false;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--recall") {
      do_recall = true;
    } else if (a == "--list") {
      list = true;
    } else if (a == "--limit" && i + 1 < argc) {
      limit = std::atoi(argv[++i]);
    } else if (a == "--frames" && i + 1 < argc) {
      frames = std::max(1, std::atoi(argv[++i]));
    } else {
      rest.push_back(argv[i]);
    }
  }
  const fs::path root = shared_data_root();
  if (do_recall) {
    if (int r = recall("faces68", root / "faces68", limit, list); r != 0) return r;
    return recall("faces68-large", root / "faces68-large", limit, list);
  }

  std::vector<Case> cases;
  cv::VideoCapture video((root / "video/fgnet_talking_face/franck.mp4").string());
  Case franck{"franck_360x288", {}};
  cv::Mat frame;
  while (static_cast<int>(franck.images.size()) < frames && video.read(frame)) franck.images.push_back(frame.clone());
  if (!franck.images.empty()) {
    franck.name = "franck_" + std::to_string(franck.images[0].cols) + "x" + std::to_string(franck.images[0].rows);
    cases.push_back(std::move(franck));
  }
  for (const char* photo : {"faces68/lfpw/image_0001.png", "faces68/helen/2086996835_5.jpg"}) {
    const cv::Mat image = cv::imread((root / photo).string(), cv::IMREAD_COLOR);
    if (image.empty()) continue;
    cases.push_back({fs::path(photo).stem().string() + "_" + std::to_string(image.cols) + "x" + std::to_string(image.rows), {image}});
  }
  if (cases.empty()) {
    std::cout << "bench_detect: skipped, shared data missing under " << root.string() << "\n";
    return 0;
  }

  const std::vector<Variant> vs = variants();
  std::vector<std::unique_ptr<asm_core::FaceDetector>> detectors;
  for (const Variant& v : vs) {
    auto d = asm_core::FaceDetector::load(v.options);
    if (!d) {
      std::cerr << "bench_detect: " << d.error().message() << "\n";
      return 1;
    }
    detectors.push_back(std::make_unique<asm_core::FaceDetector>(std::move(d).value()));
  }
  for (const Case& c : cases) {
    for (std::size_t k = 0; k < vs.size(); ++k) {
      asm_core::FaceDetector* d = detectors[k].get();
      const Case* cp = &c;
      benchmark::RegisterBenchmark((vs[k].name + "/" + c.name).c_str(), [d, cp](benchmark::State& state) {
        for (auto _ : state) {
          for (const cv::Mat& im : cp->images) benchmark::DoNotOptimize(d->detect(im));
        }
        state.counters["per_image"] =
            benchmark::Counter(static_cast<double>(cp->images.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
      })->Unit(benchmark::kMillisecond);
    }
  }
  int bargc = static_cast<int>(rest.size());
  benchmark::Initialize(&bargc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  std::cout << "\nmedian of 5 passes, CPU ms per image, the ratio to haar (the best pass, and its ratio), and images with a face:\n";
  for (const Case& c : cases) {
    std::vector<double> ms(vs.size()), best(vs.size());
    std::vector<std::size_t> found(vs.size(), 0);
    for (std::size_t k = 0; k < vs.size(); ++k) {
      std::vector<double> passes;
      for (int pass = 0; pass < 5; ++pass) {
        found[k] = 0;
        const double t0 = cpu_ms();
        for (const cv::Mat& im : c.images) {
          auto boxes = detectors[k]->detect(im);
          if (boxes && !boxes->empty()) ++found[k];
        }
        passes.push_back((cpu_ms() - t0) / static_cast<double>(c.images.size()));
      }
      std::sort(passes.begin(), passes.end());
      ms[k] = passes[2];
      best[k] = passes[0];
    }
    for (std::size_t k = 0; k < vs.size(); ++k) {
      std::cout << "  " << std::left << std::setw(34) << (vs[k].name + "/" + c.name) << std::right << std::fixed << std::setprecision(2)
                << std::setw(9) << ms[k] << " ms   x" << ms[k] / ms[1] << "   (best " << best[k] << " ms, x" << best[k] / best[1] << ")   faces in "
                << found[k] << " of " << c.images.size() << "\n";
    }
  }
  return 0;
}
