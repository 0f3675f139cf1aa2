// bench_template_fit: does the template fit read identity as expression? Every figure of the
// template-fit criteria, on real faces, with fit_annotation exactly as the annotator's auto-fit
// and the trainer's densification call it (default options).
//
//   bench_template_fit [--limit N] [--no-franck] [--no-video] [--warm-frames N] [--worst K] [--tolerance T]
//
// (--tolerance: FitAnnotationOptions::function_tolerance for every fit of 1 and 2.)
// 1. faces68-large (../shared/data/faces68-large/{afw,helen_train}, 1,166 crops with human 68
//    points; --limit N: every k-th crop, N in all): each photo and its mirror (x -> W - 1 - x, the
//    points re-indexed by the iBUG mirror map) are fitted. Printed: the largest and mean
//    |pitch - pitch'|, |yaw + yaw'|, |roll + roll'| (degrees) and |w_k - w'_mirror(k)| over the
//    anthropometric (identity) weights, the photos beyond 2 degrees / 0.05; the RMS before the
//    landing (fit_rms_px; also / inter-ocular distance, points 36-45) mean and worst; ms per fit.
// 2. franck (one person): the 11 full-size frames franck_NNNNN.jpg, and 11 evenly spaced frames
//    of franck.mp4 (frame i * (n - 1) / 10), their 68 points from dlib's predictor (the tracker's
//    dlib_landmark_source, largest face), each fitted cold: the standard deviation of every
//    identity weight over the 11 fits (largest printed, criterion <= 0.1).
// 3. Bounds: over all fits of 1 and 2, the weights within 1e-6 of a default bound: anthropometric
//    at -1 / +1, expression at 1, and (apart) expression at 0, the unit off.
// 4. Per-frame cost: the first N (--warm-frames, 300) frames of franck.mp4 tracked by dlib (detect
//    once, then predict from the previous shape), each densified by tracker::SparseToDense as the
//    embedded default does (a cold fit, then warm fits); ms per warm fit against dlib's predict.
// Times are CPU-bound and noisy on a shared machine: compare figures of the same run.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/tracker/landmark_source.h"
#include "avateer/tracker/sparse_to_dense.h"
#include "shared_data.h"
#include "template_fit_metrics.h"

namespace fs = std::filesystem;
using namespace avateer;
using face::fit_metrics::BoundCount;
using face::fit_metrics::MirrorGap;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

using bench::shared_data_root;

struct Fit {
  schema::Pose pose;
  face::Weights weights;
  double rms_px = 0;
  double ms = 0;
};

face::FitAnnotationOptions g_options;  // the fit's options: defaults, or --tolerance

Result<Fit> fit(const face::FaceTemplate& t, const Eigen::MatrixX2d& pts68, int w, int h) {
  auto pts = face::ibug68_points(t, pts68);
  if (!pts) return pts.error();
  const auto t0 = std::chrono::steady_clock::now();
  auto f = face::fit_annotation(t, *pts, w, h, g_options);
  const double ms = ms_since(t0);
  if (!f) return f.error();
  return Fit{f->face.pose, f->face.weights, f->fit_rms_px, ms};
}

struct Photo {
  std::string name;
  Eigen::MatrixX2d points;
  int width = 0, height = 0;
};

std::vector<Photo> list_photos(const fs::path& root, int limit) {
  std::vector<fs::path> files;
  for (const char* folder : {"afw", "helen_train"}) {
    if (!fs::is_directory(root / folder)) continue;
    for (const auto& e : fs::directory_iterator(root / folder)) {
      if (e.path().extension() == ".pts") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<fs::path> chosen;
  if (limit > 0 && static_cast<std::size_t>(limit) < files.size()) {
    for (int i = 0; i < limit; ++i) chosen.push_back(files[static_cast<std::size_t>(i) * files.size() / static_cast<std::size_t>(limit)]);
  } else {
    chosen = files;
  }
  std::vector<Photo> photos;
  for (const fs::path& pts : chosen) {
    auto p = schema::read_pts(pts);
    fs::path image = pts;
    image.replace_extension(".jpg");
    const cv::Mat m = cv::imread(image.string(), cv::IMREAD_COLOR);
    if (!p || m.empty()) {
      std::fprintf(stderr, "bench_template_fit: skipping %s (unreadable points or image)\n", pts.string().c_str());
      continue;
    }
    photos.push_back({pts.parent_path().filename().string() + "/" + pts.stem().string(), *p, m.cols, m.rows});
  }
  return photos;
}

void print_spread(const char* label, const std::vector<Fit>& fits, const std::map<std::string, schema::BlendshapeGroup>& groups) {
  std::vector<face::Weights> w;
  for (const Fit& f : fits) w.push_back(f.weights);
  const auto spread = face::fit_metrics::weight_spread(w, groups, schema::BlendshapeGroup::kAnthropometric);
  double worst = 0;
  std::string worst_name;
  std::printf("%s: %zu fits; identity weight standard deviations:", label, fits.size());
  for (const auto& [name, sd] : spread) {
    std::printf(" %s %.3f", name.c_str(), sd);
    if (sd > worst) {
      worst = sd;
      worst_name = name;
    }
  }
  std::printf("\n%s: largest identity standard deviation %.4f (%s; criterion <= 0.1)\n", label, worst, worst_name.c_str());
  std::printf("%s: pitch/yaw/roll per frame:", label);
  for (const Fit& f : fits) {
    const auto a = face::fit_metrics::head_angles(f.pose);
    std::printf(" (%.1f %.1f %.1f)", a.pitch, a.yaw, a.roll);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  int limit = 0, warm_frames = 300, worst_k = 5;
  bool do_franck = true, do_video = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--limit" && i + 1 < argc)
      limit = std::atoi(argv[++i]);
    else if (a == "--warm-frames" && i + 1 < argc)
      warm_frames = std::atoi(argv[++i]);
    else if (a == "--worst" && i + 1 < argc)
      worst_k = std::atoi(argv[++i]);
    else if (a == "--no-franck")
      do_franck = false;
    else if (a == "--tolerance" && i + 1 < argc)
      g_options.function_tolerance = std::atof(argv[++i]);
    else if (a == "--no-video")
      do_video = false;
    else {
      std::cerr << "usage: bench_template_fit [--limit N] [--no-franck] [--no-video] [--warm-frames N] [--worst K] [--tolerance T]\n";
      return 2;
    }
  }
  const fs::path large = shared_data_root() / "faces68-large";
  const fs::path franck_dir = shared_data_root() / "video/fgnet_talking_face";
  if (!fs::is_directory(large)) {
    std::cout << "bench_template_fit: skipped, shared data missing: " << large.string() << "\n";
    return 0;
  }
  auto fail = [](const Error& e) {
    std::cerr << "bench_template_fit: " << e.message() << "\n";
    return 1;
  };
  const face::FaceTemplate t = face::generate_default_template();
  const auto groups = face::fit_metrics::shape_groups(t);
  const std::vector<int> mirror = face::fit_metrics::ibug68_mirror(t);
  BoundCount bounds;

  // 1. faces68-large and mirrors.
  const std::vector<Photo> photos = list_photos(large, limit);
  struct Row {
    std::string name;
    MirrorGap gap;
    double rms_px, nme;
  };
  std::vector<Row> rows;
  double ms_sum = 0, rms_sum = 0, rms_worst = 0, nme_sum = 0, nme_worst = 0;
  MirrorGap worst, mean;
  long over_pitch = 0, over_yaw = 0, over_roll = 0, over_identity = 0, over_any = 0, fits = 0;
  std::string worst_rms_name;
  double identity_abs = 0, expression_abs = 0;
  long identity_n = 0, expression_n = 0;
  for (std::size_t i = 0; i < photos.size(); ++i) {
    const Photo& p = photos[i];
    auto a = fit(t, p.points, p.width, p.height);
    if (!a) return fail(a.error());
    auto b = fit(t, face::fit_metrics::mirror_points68(p.points, p.width, mirror), p.width, p.height);
    if (!b) return fail(b.error());
    const MirrorGap g = face::fit_metrics::mirror_gap(a->pose, a->weights, b->pose, b->weights, groups);
    const double iod = (p.points.row(36) - p.points.row(45)).norm();
    for (const Fit* f : {&*a, &*b}) {
      ms_sum += f->ms;
      rms_sum += f->rms_px;
      nme_sum += f->rms_px / iod;
      if (f->rms_px > rms_worst) worst_rms_name = p.name;
      rms_worst = std::max(rms_worst, f->rms_px);
      nme_worst = std::max(nme_worst, f->rms_px / iod);
      bounds.add(f->weights, groups);
      for (const auto& [name, w] : f->weights) {
        const schema::BlendshapeGroup g = groups.at(name);
        if (g == schema::BlendshapeGroup::kAnthropometric) identity_abs += std::abs(w), ++identity_n;
        if (g == schema::BlendshapeGroup::kExpression) expression_abs += std::abs(w), ++expression_n;
      }
      ++fits;
    }
    rows.push_back({p.name, g, a->rms_px, a->rms_px / iod});
    worst.pitch = std::max(worst.pitch, g.pitch);
    worst.yaw = std::max(worst.yaw, g.yaw);
    worst.roll = std::max(worst.roll, g.roll);
    worst.identity = std::max(worst.identity, g.identity);
    worst.expression = std::max(worst.expression, g.expression);
    mean.pitch += g.pitch;
    mean.yaw += g.yaw;
    mean.roll += g.roll;
    mean.identity += g.identity;
    mean.expression += g.expression;
    over_pitch += g.pitch > 2;
    over_yaw += g.yaw > 2;
    over_roll += g.roll > 2;
    over_identity += g.identity > 0.05;
    over_any += g.pitch > 2 || g.yaw > 2 || g.roll > 2 || g.identity > 0.05;
    if ((i + 1) % 200 == 0) std::fprintf(stderr, "bench_template_fit: %zu / %zu photos\n", i + 1, photos.size());
  }
  const double n = static_cast<double>(photos.size());
  std::printf("faces68-large: %zu photos + their mirrors, %ld fits, %.2f ms per fit (fit_annotation, default options)\n", photos.size(), fits,
              ms_sum / static_cast<double>(fits));
  std::printf(
      "mirror gap, largest (mean): pitch %.3g (%.3g) deg, yaw %.3g (%.3g) deg, roll %.3g (%.3g) deg, identity %.3g (%.3g), "
      "expression %.3g (%.3g)\n",
      worst.pitch, mean.pitch / n, worst.yaw, mean.yaw / n, worst.roll, mean.roll / n, worst.identity, mean.identity / n, worst.expression,
      mean.expression / n);
  std::printf("photos beyond the criteria: pitch %ld, yaw %ld, roll %ld (> 2 deg), identity %ld (> 0.05); any %ld of %zu\n", over_pitch, over_yaw,
              over_roll, over_identity, over_any, photos.size());
  std::printf("fit_rms_px (before the landing): mean %.3f px, worst %.3f px (%s); NME (/ IOD 36-45) mean %.4f, worst %.4f\n",
              rms_sum / static_cast<double>(fits), rms_worst, worst_rms_name.c_str(), nme_sum / static_cast<double>(fits), nme_worst);
  std::printf("mean |weight|: identity %.3f, expression %.3f\n", identity_abs / std::max(1L, identity_n),
              expression_abs / std::max(1L, expression_n));
  std::sort(rows.begin(), rows.end(), [](const Row& x, const Row& y) { return x.gap.identity > y.gap.identity; });
  for (int k = 0; k < worst_k && k < static_cast<int>(rows.size()); ++k) {
    const Row& r = rows[static_cast<std::size_t>(k)];
    std::printf("  worst identity gap %-24s %.3g (%s)  pitch %.3g yaw %.3g roll %.3g  RMS %.2f px\n", r.name.c_str(), r.gap.identity,
                r.gap.identity_shape.c_str(), r.gap.pitch, r.gap.yaw, r.gap.roll, r.rms_px);
  }
  std::sort(rows.begin(), rows.end(), [](const Row& x, const Row& y) { return x.gap.pitch > y.gap.pitch; });
  for (int k = 0; k < worst_k && k < static_cast<int>(rows.size()); ++k) {
    const Row& r = rows[static_cast<std::size_t>(k)];
    std::printf("  worst pitch gap    %-24s %.3g deg  yaw %.3g roll %.3g identity %.3g  RMS %.2f px\n", r.name.c_str(), r.gap.pitch, r.gap.yaw,
                r.gap.roll, r.gap.identity, r.rms_px);
  }

  // 1b. faces68 (21 photos, the fit_data_test set): the same fit's NME before the landing.
  if (const fs::path small = shared_data_root() / "faces68"; fs::is_directory(small)) {
    double sum = 0, worst_nme = 0;
    int n68 = 0;
    for (const char* folder : {"helen", "lfpw", "300vw"}) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(small / folder)) {
        if (e.path().extension() == ".pts") files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      for (const fs::path& pts : files) {
        auto p = schema::read_pts(pts);
        cv::Mat m;
        for (const char* ext : {".jpg", ".png"}) {
          fs::path image = pts;
          image.replace_extension(ext);
          if (m.empty() && fs::exists(image)) m = cv::imread(image.string(), cv::IMREAD_COLOR);
        }
        if (!p || m.empty()) continue;
        auto f = fit(t, *p, m.cols, m.rows);
        if (!f) return fail(f.error());
        const double nme = f->rms_px / (p->row(36) - p->row(45)).norm();
        sum += nme;
        worst_nme = std::max(worst_nme, nme);
        ++n68;
      }
    }
    std::printf("faces68: %d photos, fit_annotation NME before the landing: mean %.4f, worst %.4f\n", n68, sum / std::max(1, n68), worst_nme);
  }

  // 2. franck.
  if (do_franck || do_video) {
    auto source = tracker::dlib_landmark_source();
    if (!source) return fail(source.error());
    const auto fit_frame = [&](const cv::Mat& bgr, std::vector<Fit>& out) -> Status {
      auto faces = (*source)->find_faces(bgr);
      if (!faces) return faces.error();
      if (faces->empty()) return Ok{};
      auto f = fit(t, faces->front(), bgr.cols, bgr.rows);
      if (!f) return f.error();
      bounds.add(f->weights, groups);
      out.push_back(*f);
      return Ok{};
    };
    if (do_franck) {
      std::vector<fs::path> jpgs;
      for (const auto& e : fs::directory_iterator(franck_dir)) {
        if (e.path().extension() == ".jpg" && e.path().stem().string().rfind("franck_", 0) == 0) jpgs.push_back(e.path());
      }
      std::sort(jpgs.begin(), jpgs.end());
      std::vector<Fit> out;
      for (const fs::path& j : jpgs) {
        const cv::Mat m = cv::imread(j.string(), cv::IMREAD_COLOR);
        if (Status s = fit_frame(m, out); !s) return fail(s.error());
      }
      std::printf("franck jpg frames: %zu images, %zu with a face\n", jpgs.size(), out.size());
      print_spread("franck jpg", out, groups);
    }
    if (do_video) {
      cv::VideoCapture cap((franck_dir / "franck.mp4").string());
      const int count = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT));
      std::vector<int> wanted;
      for (int i = 0; i < 11; ++i) wanted.push_back(static_cast<int>(static_cast<long>(i) * (count - 1) / 10));
      std::vector<Fit> out;
      cv::Mat frame;
      for (int index = 0, next = 0; next < 11 && cap.read(frame); ++index) {
        if (index != wanted[static_cast<std::size_t>(next)]) continue;
        ++next;
        if (Status s = fit_frame(frame, out); !s) return fail(s.error());
      }
      std::printf("franck.mp4: 11 evenly spaced of %d frames (0 .. %d), %zu with a face\n", count, wanted.back(), out.size());
      print_spread("franck.mp4", out, groups);

      // 4. Per-frame cost on consecutive frames.
      cap.open((franck_dir / "franck.mp4").string());
      tracker::SparseToDense densify(t);
      std::vector<double> warm_ms, predict_ms;
      double cold_ms = 0;
      std::optional<tracker::SourceFit> last;
      for (int k = 0; k < warm_frames && cap.read(frame); ++k) {
        Result<tracker::SourceFit> sf = Error(ErrorKind::kInvalid, "bench", "", "");
        const auto t0 = std::chrono::steady_clock::now();
        if (!last) {
          auto boxes = (*source)->detect(frame);
          if (!boxes) return fail(boxes.error());
          if (boxes->empty()) continue;
          sf = (*source)->fit(frame, boxes->front());
        } else {
          sf = (*source)->track(frame, *last);
          predict_ms.push_back(ms_since(t0));
        }
        if (!sf) return fail(sf.error());
        last = *sf;
        const auto t1 = std::chrono::steady_clock::now();
        auto d = densify.fit(sf->points68, frame.cols, frame.rows);
        if (!d) return fail(d.error());
        (d->cold ? cold_ms : warm_ms.emplace_back()) = ms_since(t1);
      }
      double warm = 0, predict = 0;
      for (double v : warm_ms) warm += v;
      for (double v : predict_ms) predict += v;
      warm /= std::max<std::size_t>(1, warm_ms.size());
      predict /= std::max<std::size_t>(1, predict_ms.size());
      std::printf(
          "per frame (franck.mp4, %zu tracked frames): warm fit %.3f ms (SparseToDense), cold %.2f ms, dlib predict %.3f ms; "
          "(predict + warm fit) / predict = %.2fx\n",
          warm_ms.size(), warm, cold_ms, predict, (predict + warm) / predict);
    }
  }

  // 3. Bounds.
  std::printf(
      "bounds over %ld weights of all fits: identity at +-1 %ld of %ld, expression at 1 %ld of %ld, expression at 0 %ld; "
      "saturated (identity +-1, expression 1) %.2f%%, every bound (expression 0 too) %.2f%%\n",
      bounds.weights(), bounds.identity_at_bound, bounds.identity, bounds.expression_at_upper, bounds.expression, bounds.expression_at_lower,
      100 * bounds.fraction_saturated(), 100 * bounds.fraction_all());
  return 0;
}
