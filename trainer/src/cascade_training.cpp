// Step 2 of the cascade training: the stages' regressions (cascade_training.h).
#include "avateer/trainer/cascade_training.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avateer/asm_core/cascade.h"
#include "avateer/asm_core/search.h"
#include "cascade_internal.h"

namespace avateer::trainer {
namespace {

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "train_cascade", field, what); }

// Descriptors and true updates of every start at stage `stage`, read with one fitter per thread.
struct StageData {
  Eigen::MatrixXf x;  // F x S
  Eigen::MatrixXf y;  // U x S
};

}  // namespace

Status validate(const CascadeTrainOptions& o, int n) {
  if (o.stages.empty() || o.stages.size() > 32) return invalid("options.stages", "expected 1..32 stages, found " + std::to_string(o.stages.size()));
  for (std::size_t k = 0; k < o.stages.size(); ++k) {
    const CascadeStageSettings& s = o.stages[k];
    if (!(s.frame_radius >= 4 && s.frame_radius <= 256) || !(s.patch_half > 0 && s.patch_half <= 4)) {
      return invalid("options.stages[" + std::to_string(k) + "]", "expected frame_radius 4..256 pixels and patch_half in (0, 4]");
    }
  }
  if (o.hat.cells < 1 || o.hat.cells > 8 || o.hat.bins < 2 || o.hat.bins > 16) return invalid("options.hat", "expected 1..8 cells and 2..16 bins");
  if (o.starts < 1) return invalid("options.starts", "expected >= 1, found " + std::to_string(o.starts));
  if (!(o.ridge > 0) || !std::isfinite(o.ridge)) return invalid("options.ridge", "expected a finite value > 0");
  if (!(o.tracking_share >= 0 && o.tracking_share <= 1)) return invalid("options.tracking_share", "expected 0..1");
  if (!(o.start_shift >= 0) || !(o.start_log_scale >= 0) || !(o.start_rotation_deg >= 0)) {
    return invalid("options.start_shift", "start jitters must be >= 0");
  }
  if (o.threads < 1) return invalid("options.threads", "expected >= 1");
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (int v : o.feature_landmarks) {
    if (v < 0 || v >= n || seen[static_cast<std::size_t>(v)]) {
      return invalid("options.feature_landmarks", "index " + std::to_string(v) + " out of 0.." + std::to_string(n - 1) + " or repeated");
    }
    seen[static_cast<std::size_t>(v)] = true;
  }
  return Ok{};
}

Result<asm_core::RegressionCascade> train_cascade(const std::vector<TrainingSample>& samples,
                                                  const std::vector<std::optional<asm_core::FaceBox>>& boxes, const asm_core::AsmModel& model,
                                                  const CascadeTrainOptions& options, const Progress& progress) {
  const int n = model.landmark_count();
  if (Status s = validate(options, n); !s) return s.error();
  if (samples.size() < 2) return invalid("samples", "needs at least 2 samples");
  if (!boxes.empty() && boxes.size() != samples.size()) return invalid("boxes", "expected none or one per sample");
  if (options.quality && model.ibug68.size() != 68 && n != 68) return invalid("model.ibug68", "the off-face test needs the 68-point map");
  std::vector<Eigen::MatrixX2d> truths;
  std::vector<cv::Mat> greys;
  truths.reserve(samples.size());
  greys.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const TrainingSample& s = samples[i];
    if (s.shape.rows() != n || !s.shape.allFinite())
      return invalid("samples[" + std::to_string(i) + "].shape", "expected " + std::to_string(n) + " finite points");
    if (s.image.empty() || s.image.depth() != CV_8U) return invalid("samples[" + std::to_string(i) + "].image", "expected a non-empty 8-bit image");
    truths.push_back(s.shape);
    cv::Mat g;
    if (s.image.channels() == 1) {
      g = s.image;
    } else {
      cv::cvtColor(s.image, g, s.image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    }
    greys.push_back(g);
  }

  // The cascade being trained: every stage's frame set, its regressor zero until trained. The
  // working model's address is stable, so the fitters see each regressor as it is written.
  asm_core::AsmModel work = model;
  work.levels.clear();
  asm_core::RegressionCascade& c = work.cascade.emplace();
  c.hat = options.hat;
  if (!options.feature_landmarks.empty()) {
    c.feature_landmarks = options.feature_landmarks;
  } else if (model.ibug68.size() == 68 && n != 68) {
    c.feature_landmarks = model.ibug68;
  } else {
    // Every landmark, or kMaxDefaultFeatureLandmarks of them evenly spread over the indices.
    const int k = std::min(n, kMaxDefaultFeatureLandmarks);
    for (int j = 0; j < k; ++j) c.feature_landmarks.push_back(static_cast<int>(static_cast<long long>(j) * n / k));
  }
  const Eigen::Index f = static_cast<Eigen::Index>(c.feature_landmarks.size()) * c.hat.size();
  const Eigen::Index u = asm_core::update_count(model.shape);
  for (const CascadeStageSettings& st : options.stages) {
    c.stages.push_back({st.frame_radius, st.patch_half, Eigen::MatrixXf::Zero(f + 1, u)});
  }

  // Each face's own state, the targets: its true shape conformed to the model as the fitter
  // conforms (weights, clamp, rounds).
  std::vector<asm_core::Conformed> targets;
  targets.reserve(truths.size());
  for (std::size_t i = 0; i < truths.size(); ++i) {
    auto t = asm_core::conform_to_model(model.shape, truths[i], model.landmarks.weights, model.shape.clamp_sigmas, 3);
    if (!t) return t.error().with_source("train_cascade: samples[" + std::to_string(i) + "]");
    targets.push_back(std::move(t).value());
  }
  std::vector<detail::Start> starts = detail::make_starts(truths, boxes, work, options);
  const int count = static_cast<int>(starts.size());
  const int stages = static_cast<int>(c.stages.size());
  const int quality_units = options.quality ? static_cast<int>(samples.size()) : 0;
  const int total = (stages + 1) * count + quality_units;
  int done = 0;
  auto report = [&](int add) {
    done += add;
    if (progress) progress(done, total);
  };

  // Conform every start (the search's first step).
  const int threads = options.threads;
  std::vector<asm_core::CascadeFitter> fitters;
  for (int t = 0; t < threads; ++t) {
    auto fitter = asm_core::CascadeFitter::create(work);
    if (!fitter) return fitter.error().with_source("train_cascade");
    fitters.push_back(std::move(fitter).value());
  }
  std::vector<int> failed(static_cast<std::size_t>(threads), 0);
  detail::parallel_ranges(count, threads, [&](int begin, int end, int t) {
    asm_core::CascadeFitter& fit = fitters[static_cast<std::size_t>(t)];
    for (int k = begin; k < end; ++k) {
      detail::Start& s = starts[static_cast<std::size_t>(k)];
      if (!fit.start(s.shape)) {
        ++failed[static_cast<std::size_t>(t)];
        continue;
      }
      s.pose = fit.pose();
      s.b = fit.b();
    }
  });
  if (std::accumulate(failed.begin(), failed.end(), 0) > 0) return invalid("starts", "a start shape could not be conformed (zero size)");
  report(count);

  StageData data;
  for (int stage = 0; stage < stages; ++stage) {
    data.x.resize(f, count);
    data.y.resize(u, count);
    std::vector<Status> errors(static_cast<std::size_t>(threads), Status(Ok{}));
    detail::parallel_ranges(count, threads, [&](int begin, int end, int t) {
      asm_core::CascadeFitter& fit = fitters[static_cast<std::size_t>(t)];
      for (int k = begin; k < end; ++k) {
        const detail::Start& s = starts[static_cast<std::size_t>(k)];
        if (Status ok = fit.set_image(greys[static_cast<std::size_t>(s.sample)], s.centre, s.radius); !ok) {
          errors[static_cast<std::size_t>(t)] = ok;
          return;
        }
        fit.set_state(s.pose, s.b);
        fit.describe(stage, data.x.col(k).data());
        const asm_core::Conformed& target = targets[static_cast<std::size_t>(s.sample)];
        data.y.col(k) = asm_core::update_toward(s.pose, s.b, target.pose, target.b).cast<float>();
      }
    });
    for (const Status& e : errors) {
      if (!e) return e.error();
    }
    report(count / 2);
    Result<Eigen::MatrixXd> w = detail::ridge_regression(data.x, data.y, Eigen::VectorXd(), options.ridge, threads);
    if (!w) return w.error().with_source("train_cascade: stage " + std::to_string(stage));
    c.stages[static_cast<std::size_t>(stage)].regressor = w->cast<float>();
    // Move every start as the search does: the float regressor, regress_update, update.
    detail::parallel_ranges(count, threads, [&](int begin, int end, int t) {
      asm_core::CascadeFitter& fit = fitters[static_cast<std::size_t>(t)];
      Eigen::VectorXd step;
      for (int k = begin; k < end; ++k) {
        detail::Start& s = starts[static_cast<std::size_t>(k)];
        asm_core::regress_update(c.stages[static_cast<std::size_t>(stage)], data.x.col(k).data(), f, step);
        fit.set_state(s.pose, s.b);
        fit.update(step);
        s.pose = fit.pose();
        s.b = fit.b();
      }
    });
    report(count - count / 2);
  }
  data.y.resize(0, 0);

  if (options.quality) {
    const int base = done;
    auto quality_progress = [&](int d, int) {
      done = base + d;
      if (progress) progress(done, total);
    };
    if (Status q = detail::train_quality(greys, truths, starts, data.x, work, c, options, quality_progress); !q) return q.error();
  }
  return c;
}

}  // namespace avateer::trainer
