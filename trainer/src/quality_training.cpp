// Step 3 of the cascade training: the off-face test (cascade_training.h).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "avateer/asm_core/cascade.h"
#include "cascade_internal.h"

namespace avateer::trainer::detail {
namespace {

constexpr int kProbesPerSample = 4;  // the fit from start 0, one wrong box, two moved truths
constexpr double kPi = 3.14159265358979323846;

// The true shape moved by a random similarity: up to 0.6 eye distances, a scale of about
// exp(N(0, 0.2)), a rotation of about N(0, 15 degrees), about its centroid.
Eigen::MatrixX2d moved_truth(const Eigen::MatrixX2d& truth, double iod, Random& r) {
  const Eigen::Vector2d c(truth.col(0).mean(), truth.col(1).mean());
  const double dist = 0.6 * iod * r.uniform(), dir = 2 * kPi * r.uniform();
  const double scale = std::exp(0.2 * r.normal()), angle = 15.0 * kPi / 180.0 * r.normal();
  const double ca = scale * std::cos(angle), sa = scale * std::sin(angle);
  Eigen::MatrixX2d s(truth.rows(), 2);
  for (Eigen::Index i = 0; i < truth.rows(); ++i) {
    const double x = truth(i, 0) - c.x(), y = truth(i, 1) - c.y();
    s(i, 0) = c.x() + dist * std::cos(dir) + ca * x - sa * y;
    s(i, 1) = c.y() + dist * std::sin(dir) + sa * x + ca * y;
  }
  return s;
}

// A deliberately wrong box: the true box moved 0.7-1.5 widths (half the time), or scaled by 0.4 or
// 2.5 about its centre.
asm_core::FaceBox wrong_box(const asm_core::FaceBox& truth, Random& r) {
  asm_core::FaceBox b = truth;
  const double pick = r.uniform();
  if (pick < 0.5) {
    const double dist = (0.7 + 0.8 * r.uniform()) * truth.width, dir = 2 * kPi * r.uniform();
    b.x += dist * std::cos(dir);
    b.y += dist * std::sin(dir);
  } else {
    const double f = pick < 0.75 ? 0.4 : 2.5;
    const Eigen::Vector2d c = truth.centre();
    b.width *= f;
    b.height *= f;
    b.x = c.x() - 0.5 * b.width;
    b.y = c.y() - 0.5 * b.height;
  }
  return b;
}

Eigen::Vector2d centroid(const Eigen::MatrixX2d& s) { return {s.col(0).mean(), s.col(1).mean()}; }
double rms_radius(const Eigen::MatrixX2d& s) {
  const Eigen::Vector2d c = centroid(s);
  return std::sqrt(((s.col(0).array() - c.x()).square() + (s.col(1).array() - c.y()).square()).mean());
}

}  // namespace

Status train_quality(const std::vector<cv::Mat>& greys, const std::vector<Eigen::MatrixX2d>& truths, const std::vector<Start>& starts,
                     const Eigen::MatrixXf& last_stage_x, const asm_core::AsmModel& model, asm_core::RegressionCascade& cascade,
                     const CascadeTrainOptions& options, const std::function<void(int, int)>& progress) {
  const int samples = static_cast<int>(truths.size());
  const int per = options.starts;
  const int probes = samples * kProbesPerSample;
  const int threads = options.threads;
  std::vector<asm_core::CascadeFitter> fitters;
  for (int t = 0; t < threads; ++t) {
    auto f = asm_core::CascadeFitter::create(model);
    if (!f) return f.error().with_source("train_quality");
    fitters.push_back(std::move(f).value());
  }
  const Eigen::Index d = fitters[0].descriptor_size();
  const int last = fitters[0].stage_count() - 1;
  Eigen::MatrixXf x(d, probes);
  Eigen::MatrixXf y(1, probes);
  std::vector<Status> errors(static_cast<std::size_t>(threads), Status(Ok{}));
  parallel_ranges(samples, threads, [&](int begin, int end, int t) {
    asm_core::CascadeFitter& fit = fitters[static_cast<std::size_t>(t)];
    Eigen::VectorXd step;
    for (int i = begin; i < end; ++i) {
      Random r(item_seed(options.seed ^ 0x5157A11u, static_cast<std::uint64_t>(i)));
      const cv::Mat& grey = greys[static_cast<std::size_t>(i)];
      const Eigen::MatrixX2d& truth = truths[static_cast<std::size_t>(i)];
      const int i36 = model.ibug68.empty() ? 36 : model.ibug68[36], i45 = model.ibug68.empty() ? 45 : model.ibug68[45];
      const double iod = (truth.row(i36) - truth.row(i45)).norm();
      for (int p = 0; p < kProbesPerSample; ++p) {
        const int col = i * kProbesPerSample + p;
        Status ok = Ok{};
        if (p == 0) {
          // The fit from the sample's first start: the last stage's descriptors were read in
          // training; its state now is where the last stage ended.
          const int k = i * per;
          const Start& s = starts[static_cast<std::size_t>(k)];
          x.col(col) = last_stage_x.col(k);
          fit.set_state(s.pose, s.b);
        } else {
          const Eigen::MatrixX2d from =
              p == 1 ? placed_start(model, wrong_box(asm_core::box_for_shape(model.box, truth), r), 0.0) : moved_truth(truth, iod, r);
          ok = fit.set_image(grey, centroid(from), rms_radius(from));
          if (ok && !fit.start(from)) ok = Error(ErrorKind::kInvalid, "train_quality", "start", "zero size");
          if (ok) {
            // A wrong box runs the stages before the last; a moved truth is the last stage's input.
            if (p == 1) {
              for (int st = 0; st < last; ++st) fit.run_stage(st);
            }
            fit.describe(last, x.col(col).data());
            asm_core::regress_update(cascade.stages[static_cast<std::size_t>(last)], x.col(col).data(), d, step);
            fit.update(step);
          }
        }
        if (!ok) {
          errors[static_cast<std::size_t>(t)] = ok;
          return;
        }
        y(0, col) = nme68(fit.shape(), truth, model.ibug68) <= kOffFaceNme ? 1.0f : -1.0f;
      }
    }
  });
  for (const Status& e : errors) {
    if (!e) return e;
  }
  if (progress) progress(samples / 2, samples);
  const int on = static_cast<int>((y.array() > 0).count()), off = probes - on;
  if (on == 0 || off == 0) {
    return Error(ErrorKind::kInvalid, "train_quality", "probes",
                 "the training fits are all " + std::string(on ? "on" : "off") + " the face: the off-face test cannot be learned");
  }
  // Classes weighted equally (the weights sum to the probe count).
  Eigen::VectorXd w(probes);
  for (int j = 0; j < probes; ++j) w[j] = y(0, j) > 0 ? 0.5 * probes / on : 0.5 * probes / off;
  Result<Eigen::MatrixXd> lda = ridge_regression(x, y, w, options.ridge, threads);
  if (!lda) return lda.error().with_source("train_quality");
  cascade.quality_weights = lda->col(0).cast<float>();
  cascade.quality_threshold = 0;
  // The threshold maximising the balanced accuracy over the training probes.
  std::vector<std::pair<double, bool>> scored(static_cast<std::size_t>(probes));
  for (int j = 0; j < probes; ++j) scored[static_cast<std::size_t>(j)] = {asm_core::quality_score(cascade, x.col(j).data(), d), y(0, j) > 0};
  std::sort(scored.begin(), scored.end());
  // Threshold between scored[k - 1] and scored[k]: the first k are called off the face.
  double best = -1, threshold = 0;
  int off_below = 0, on_below = 0;
  for (int k = 0; k <= probes; ++k) {
    const double balanced = 0.5 * (static_cast<double>(off_below) / off + static_cast<double>(on - on_below) / on);
    if (balanced > best) {
      best = balanced;
      threshold = k == 0        ? scored[0].first - 1
                  : k == probes ? scored[static_cast<std::size_t>(k - 1)].first + 1
                                : 0.5 * (scored[static_cast<std::size_t>(k - 1)].first + scored[static_cast<std::size_t>(k)].first);
    }
    if (k < probes) (scored[static_cast<std::size_t>(k)].second ? on_below : off_below) += 1;
  }
  // Scaled so that the logistic quality spans (0, 1): one standard deviation of the training
  // scores is 4 units of the score (the decision, score above the threshold, is unchanged).
  double mean = 0, sq = 0;
  for (const auto& [v, label] : scored) mean += v;
  mean /= probes;
  for (const auto& [v, label] : scored) sq += (v - mean) * (v - mean);
  const double spread = std::sqrt(sq / probes);
  const double k = spread > 0 ? 4.0 / spread : 1.0;
  cascade.quality_weights *= static_cast<float>(k);
  cascade.quality_threshold = threshold * k;
  if (progress) progress(samples, samples);
  return Ok{};
}

}  // namespace avateer::trainer::detail
