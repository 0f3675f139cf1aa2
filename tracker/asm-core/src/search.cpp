// The multi-resolution search loop and the Searcher (search.h).
#include "avateer/asm_core/search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "avateer/asm_core/cascade.h"
#include "search_conform.h"

namespace avateer::asm_core {

struct Searcher::State {
  const AsmModel* model = nullptr;
  SearchOptions options;
  Eigen::Index n = 0;
  double clamp_sigmas = 3;
  bool uniform = true;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd weights, limit;
  Pyramid pyramid;
  RegionScratch region_scratch;
  cv::Mat region_image;
  ProfileSampler sampler;
  Eigen::MatrixX2d shape, directions;
  Eigen::VectorXd suggested, cost_scratch;
  detail::ConformBuffers conform;
  FitResult result;
  // The searched subset (search_stride > 1; empty: every landmark), ascending, and the conform's
  // weights for it (the landmark weights there, 0 elsewhere) with their normal matrix.
  std::vector<Eigen::Index> subset;
  Eigen::VectorXd subset_weights;
  Eigen::LLT<Eigen::MatrixXd> subset_llt;
  // Version-2 models: the regression search (cascade.h) instead of the profile search.
  std::optional<CascadeFitter> cascade;
  bool tracking = false;  // run_cascade is serving fit_from

  bool uses_subset(int level) const { return !subset.empty() && !(options.full_level0 && level == 0); }
  Eigen::Index searched_count(bool sub) const { return sub ? static_cast<Eigen::Index>(subset.size()) : n; }
  Eigen::Index searched(bool sub, Eigen::Index k) const { return sub ? subset[static_cast<std::size_t>(k)] : k; }
  detail::ConformInputs conform_inputs(bool sub = false) const {
    if (sub) return {&model->shape, &subset_weights, &limit, &subset_llt, false};
    return {&model->shape, &weights, &limit, &llt, uniform};
  }
  void xy_to_shape() {
    for (Eigen::Index i = 0; i < n; ++i) shape(i, 0) = conform.xy[2 * i], shape(i, 1) = conform.xy[2 * i + 1];
  }
  int suggest_shape(const Pyramid& pyramid, int level, bool sub);
  double level0_cost(const Pyramid& pyramid);
  bool begin(const Eigen::MatrixX2d& start);  // conform the start (b from 0)
  void run_level(const Pyramid& pyramid, int level);
  void finish(const Pyramid& pyramid);
  void map_state(double scale, const Eigen::Vector2d& offset);
};

namespace {

Error invalid_model(const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, "Searcher::create", "model." + field, what);
}

std::string num(long long v) { return std::to_string(v); }

// The landmarks search_stride k searches: i % k == 0 or i in ibug68, ascending; empty when that is
// every landmark (k = 1, or a 68-point model whose every point is in ibug68).
std::vector<Eigen::Index> searched_subset(Eigen::Index n, int k, const std::vector<int>& ibug68) {
  std::vector<bool> on(static_cast<std::size_t>(n), false);
  for (Eigen::Index i = 0; i < n; i += k) on[static_cast<std::size_t>(i)] = true;
  for (int i : ibug68) on[static_cast<std::size_t>(i)] = true;
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (on[static_cast<std::size_t>(i)]) out.push_back(i);
  }
  if (static_cast<Eigen::Index>(out.size()) == n) out.clear();
  return out;
}

}  // namespace

// A version-2 model: the searcher is a CascadeFitter and the result's bookkeeping.
Result<Searcher> Searcher::create_cascade(const AsmModel& model, const SearchOptions& options) {
  if (options.conform_rounds < 1) return Error(ErrorKind::kInvalid, "Searcher::create", "options.conform_rounds", "expected >= 1");
  if (options.tracking_start_stage < 0) {
    return Error(ErrorKind::kInvalid, "Searcher::create", "options.tracking_start_stage", "expected >= 0");
  }
  auto fitter = CascadeFitter::create(model, options.clamp_sigmas, options.conform_rounds);
  if (!fitter) return fitter.error().with_source("Searcher::create");
  auto st = std::make_unique<State>();
  st->model = &model;
  st->options = options;
  st->n = model.landmark_count();
  st->cascade.emplace(std::move(fitter).value());
  st->shape.resize(st->n, 2);  // fit() places the mean here
  st->result.shape.resize(st->n, 2);
  st->result.b.resize(model.shape.mode_count());
  st->result.iterations.assign(model.cascade->stages.size(), 0);
  return Searcher(std::move(st));
}

// Runs the cascade from `start` (image pixels) from stage `first`, and fills the result.
Status Searcher::run_cascade(const cv::Mat& image, const Eigen::MatrixX2d& start, int first) {
  State& s = *state_;
  CascadeFitter& f = *s.cascade;
  double cx = start.col(0).mean(), cy = start.col(1).mean();
  const double radius = std::sqrt(((start.col(0).array() - cx).square() + (start.col(1).array() - cy).square()).mean());
  if (Status ok = f.set_image(image, Eigen::Vector2d(cx, cy), radius); !ok) return ok.error();
  if (!f.start(start)) return Error(ErrorKind::kInvalid, "Searcher", "start", "all points coincide (zero size)");
  // Tracking: by default the mean at the previous shape's pose, the kind of start the cascade was
  // trained on, so no shape error carries from frame to frame.
  if (first == s.options.tracking_start_stage && s.tracking && s.options.tracking_from_mean) {
    f.set_state(f.pose(), Eigen::VectorXd::Zero(f.b().size()));
  }
  f.run(first);
  FitResult& out = s.result;
  out.shape = f.shape();
  out.b = f.b();
  out.pose = f.pose();
  out.mean_cost = f.quality_score();
  out.quality = s.model->cascade->quality_weights.size() ? quality_of_score(out.mean_cost) : 1.0;
  for (std::size_t k = 0; k < out.iterations.size(); ++k) out.iterations[k] = static_cast<int>(k) >= first ? 1 : 0;
  out.converged = true;
  return Ok{};
}

Result<Searcher> Searcher::create(const AsmModel& model, const SearchOptions& options) {
  const ShapeModel& sm = model.shape;
  const Eigen::Index n = sm.mean.size() / 2;
  if (n < 2 || sm.mean.size() != 2 * n) return invalid_model("shape.mean", "expected 2N values, N >= 2, found " + num(sm.mean.size()));
  if (sm.eigenvectors.rows() != 2 * n || sm.eigenvectors.cols() != sm.eigenvalues.size()) {
    return invalid_model("shape.eigenvectors", "expected " + num(2 * n) + " x " + num(sm.eigenvalues.size()) + ", found " +
                                                   num(sm.eigenvectors.rows()) + " x " + num(sm.eigenvectors.cols()));
  }
  if (!(sm.eigenvalues.array() > 0).all()) return invalid_model("shape.eigenvalues", "expected values > 0");
  if (model.cascade) return create_cascade(model, options);
  if (model.levels.empty()) return invalid_model("levels", "no pyramid levels");
  for (std::size_t l = 0; l < model.levels.size(); ++l) {
    const ProfileLevel& pl = model.levels[l];
    const std::string f = "levels[" + num(static_cast<long long>(l)) + "]";
    if (pl.kinds.size() != static_cast<std::size_t>(n) || pl.profiles.size() != static_cast<std::size_t>(n)) {
      return invalid_model(f + ".profiles", "expected " + num(n) + " kinds and profiles, found " + num(static_cast<long long>(pl.kinds.size())) +
                                                " and " + num(static_cast<long long>(pl.profiles.size())));
    }
    if (pl.half_length < 1 || pl.search_half_range < 1 || pl.patch_half_size < 1 || pl.patch_search_half_range < 1) {
      return invalid_model(f, "half lengths and search ranges must be >= 1");
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const ProfileModel& p = pl.profiles[static_cast<std::size_t>(i)];
      const int d = descriptor_size(pl.kinds[static_cast<std::size_t>(i)], pl);
      if (p.mean.size() != d || p.inv_covariance.rows() != d || p.inv_covariance.cols() != d) {
        return invalid_model(f + ".profiles[" + num(i) + "]", "expected a descriptor of " + num(d) + " values, found mean " + num(p.mean.size()) +
                                                                  ", inv_covariance " + num(p.inv_covariance.rows()));
      }
    }
  }
  const LandmarkInfo& li = model.landmarks;
  if (li.neighbours.size() != static_cast<std::size_t>(n)) return invalid_model("landmarks.neighbours", "expected " + num(n) + " entries");
  for (const auto& nb : li.neighbours) {
    if (nb[0] >= n || nb[1] >= n) return invalid_model("landmarks.neighbours", "index out of range");
  }
  if (li.model_normals.rows() != n) return invalid_model("landmarks.model_normals", "expected " + num(n) + " rows");
  if (li.weights.size() != n || !(li.weights.array() > 0).all()) return invalid_model("landmarks.weights", "expected " + num(n) + " values > 0");
  if (options.max_iterations < 1) return Error(ErrorKind::kInvalid, "Searcher::create", "options.max_iterations", "expected >= 1");
  if (!(options.converged_share >= 0 && options.converged_share <= 1)) {
    return Error(ErrorKind::kInvalid, "Searcher::create", "options.converged_share", "expected 0..1");
  }
  if (options.conform_rounds < 1) return Error(ErrorKind::kInvalid, "Searcher::create", "options.conform_rounds", "expected >= 1");
  if (options.search_stride < 1) {
    return Error(ErrorKind::kInvalid, "Searcher::create", "options.search_stride", "expected >= 1, found " + num(options.search_stride));
  }
  for (int i : model.ibug68) {
    if (i < 0 || i >= n) return invalid_model("ibug68", "index " + num(i) + " out of range 0.." + num(n - 1));
  }

  auto st = std::make_unique<State>();
  st->model = &model;
  st->options = options;
  st->n = n;
  st->clamp_sigmas = options.clamp_sigmas > 0 ? options.clamp_sigmas : sm.clamp_sigmas;
  st->weights = li.weights;
  detail::prepare(sm, st->weights, st->clamp_sigmas, st->limit, st->llt, st->uniform);
  detail::resize_buffers(n, sm.mode_count(), st->conform);
  if (options.search_stride > 1) {
    st->subset = searched_subset(n, options.search_stride, model.ibug68);
    st->subset_weights = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i : st->subset) st->subset_weights[i] = st->weights[i];
    Eigen::VectorXd w2(2 * n);
    for (Eigen::Index i = 0; i < n; ++i) w2[2 * i] = w2[2 * i + 1] = st->subset_weights[i];
    st->subset_llt.compute(sm.eigenvectors.transpose() * w2.asDiagonal() * sm.eigenvectors);
    if (!st->subset.empty() && (st->subset.size() < 2 || st->subset_llt.info() != Eigen::Success)) {
      return Error(ErrorKind::kInvalid, "Searcher::create", "options.search_stride",
                   num(options.search_stride) + " leaves " + num(static_cast<long long>(st->subset.size())) + " of " + num(n) +
                       " landmarks: too few to determine the shape parameters");
    }
  }
  st->sampler.reserve(model.levels);
  st->shape.resize(n, 2);
  st->directions.resize(n, 2);
  st->suggested.resize(2 * n);
  int max_d = 1;
  for (const ProfileLevel& pl : model.levels) {
    max_d = std::max({max_d, descriptor_size(ProfileKind::kNormal1d, pl), descriptor_size(ProfileKind::kPatch2d, pl)});
  }
  st->cost_scratch.resize(2 * max_d);  // mahalanobis() needs 2D
  st->result.shape.resize(n, 2);
  st->result.b.resize(sm.mode_count());
  st->result.iterations.assign(model.levels.size(), 0);
  return Searcher(std::move(st));
}

Searcher::Searcher(std::unique_ptr<State> state) : state_(std::move(state)) {}
Searcher::Searcher(Searcher&&) noexcept = default;
Searcher& Searcher::operator=(Searcher&&) noexcept = default;
Searcher::~Searcher() = default;

const FitResult& Searcher::result() const { return state_->result; }
const SearchOptions& Searcher::options() const { return state_->options; }
const Pyramid& Searcher::pyramid() const { return state_->pyramid; }

// Suggests a position for every searched landmark; the others keep their current one (weight 0 in
// the conform when `sub`). Returns how many searched landmarks moved less than half the range.
int Searcher::State::suggest_shape(const Pyramid& pyr, int level, bool sub) {
  const ProfileLevel& pl = model->levels[static_cast<std::size_t>(level)];
  const double scale = level_scale(level);
  const cv::Mat& img = pyr.levels[static_cast<std::size_t>(level)];
  landmark_directions(model->landmarks, pl.kinds, shape, conform.pose, directions);
  if (sub) {
    for (Eigen::Index i = 0; i < n; ++i) suggested[2 * i] = shape(i, 0), suggested[2 * i + 1] = shape(i, 1);
  }
  int near = 0;
  const Eigen::Index count = searched_count(sub);
  for (Eigen::Index k = 0; k < count; ++k) {
    const Eigen::Index i = searched(sub, k);
    const ProfileKind kind = pl.kinds[static_cast<std::size_t>(i)];
    const int range = kind == ProfileKind::kPatch2d ? pl.patch_search_half_range : pl.search_half_range;
    const Eigen::Vector2d p(shape(i, 0) * scale, shape(i, 1) * scale);
    const Eigen::Vector2d dir(directions(i, 0), directions(i, 1));
    sampler.sample(img, kind, pl, p, dir, range);
    const ProfileModel& pm = pl.profiles[static_cast<std::size_t>(i)];
    int best = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int c = 0; c < sampler.candidate_count(); ++c) {
      const double cost = mahalanobis(pm, sampler.descriptor(c), cost_scratch);
      if (cost < best_cost) {
        best_cost = cost;
        best = c;
      }
    }
    const Eigen::Vector2d move = sampler.image_offset(best) / scale;
    suggested[2 * i] = shape(i, 0) + move.x();
    suggested[2 * i + 1] = shape(i, 1) + move.y();
    const Eigen::Vector2i o = sampler.offset(best);
    if (2 * std::max(std::abs(o.x()), std::abs(o.y())) <= range) ++near;
  }
  return near;
}

double Searcher::State::level0_cost(const Pyramid& pyr) {
  const ProfileLevel& pl = model->levels[0];
  landmark_directions(model->landmarks, pl.kinds, shape, conform.pose, directions);
  const bool sub = uses_subset(0);
  const Eigen::Index count = searched_count(sub);
  double sum = 0;
  for (Eigen::Index k = 0; k < count; ++k) {
    const Eigen::Index i = searched(sub, k);
    const ProfileKind kind = pl.kinds[static_cast<std::size_t>(i)];
    sampler.sample(pyr.levels[0], kind, pl, Eigen::Vector2d(shape(i, 0), shape(i, 1)), Eigen::Vector2d(directions(i, 0), directions(i, 1)), 0);
    sum += mahalanobis(pl.profiles[static_cast<std::size_t>(i)], sampler.descriptor(0), cost_scratch);
  }
  return sum / static_cast<double>(count);
}

bool Searcher::State::begin(const Eigen::MatrixX2d& start) {
  for (Eigen::Index i = 0; i < n; ++i) suggested[2 * i] = start(i, 0), suggested[2 * i + 1] = start(i, 1);
  conform.b.setZero();
  if (!detail::conform(conform_inputs(), suggested, options.conform_rounds, conform)) return false;
  xy_to_shape();
  std::fill(result.iterations.begin(), result.iterations.end(), 0);
  result.converged = true;
  return true;
}

void Searcher::State::run_level(const Pyramid& pyr, int level) {
  const bool sub = uses_subset(level);
  const detail::ConformInputs in = conform_inputs(sub);
  const int needed = static_cast<int>(std::ceil(options.converged_share * static_cast<double>(searched_count(sub))));
  bool level_converged = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    const int near = suggest_shape(pyr, level, sub);
    detail::conform(in, suggested, options.conform_rounds, conform);  // keeps the last good pose if degenerate
    xy_to_shape();
    result.iterations[static_cast<std::size_t>(level)] = it + 1;
    if (near >= needed) {
      level_converged = true;
      break;
    }
  }
  result.converged = result.converged && level_converged;
}

void Searcher::State::finish(const Pyramid& pyr) {
  result.shape = shape;
  result.b = conform.b;
  result.pose = conform.pose;
  result.mean_cost = level0_cost(pyr);
  const double train = model->levels[0].train_cost_mean;
  result.quality = train > 0 && result.mean_cost > 0 ? std::min(1.0, train / result.mean_cost) : (train > 0 ? 1.0 : 0.0);
}

// Maps the current shape and pose by x -> scale x + offset (a change of frame).
void Searcher::State::map_state(double scale, const Eigen::Vector2d& offset) {
  for (Eigen::Index i = 0; i < n; ++i) {
    shape(i, 0) = scale * shape(i, 0) + offset.x();
    shape(i, 1) = scale * shape(i, 1) + offset.y();
    conform.xy[2 * i] = shape(i, 0);
    conform.xy[2 * i + 1] = shape(i, 1);
  }
  conform.pose = numerics::Similarity2d{scale, 0, offset} * conform.pose;
}

Status Searcher::fit_pyramid(const Pyramid& pyr, const Eigen::MatrixX2d& start, int start_level) {
  State& s = *state_;
  if (s.cascade) return Error(ErrorKind::kInvalid, "Searcher::fit_pyramid", "model", "a regression-cascade model has no pyramid search");
  const int levels = static_cast<int>(s.model->levels.size());
  if (pyr.level_count() < levels) {
    return Error(ErrorKind::kInvalid, "Searcher::fit_pyramid", "pyramid", "expected " + num(levels) + " levels, found " + num(pyr.level_count()));
  }
  if (start.rows() != s.n || !start.allFinite()) {
    return Error(ErrorKind::kInvalid, "Searcher::fit_pyramid", "start", "expected " + num(s.n) + " finite points, found " + num(start.rows()));
  }
  start_level = std::clamp(start_level < 0 ? levels - 1 : start_level, 0, levels - 1);
  if (!s.begin(start)) return Error(ErrorKind::kInvalid, "Searcher::fit_pyramid", "start", "all points coincide (zero size)");
  for (int level = start_level; level >= 0; --level) s.run_level(pyr, level);
  s.finish(pyr);
  return Ok{};
}

// Searches from s.shape (image pixels) level by level in the face region around (centre, radius);
// with options.refit_region the region is extracted again before each later level around the
// current shape (its centroid and RMS radius).
Status Searcher::search_region(const cv::Mat& image, const Eigen::Vector2d& centre, double radius, int start_level) {
  State& s = *state_;
  const int levels = static_cast<int>(s.model->levels.size());
  start_level = std::clamp(start_level < 0 ? levels - 1 : start_level, 0, levels - 1);
  Eigen::Vector2d c = centre;
  double r = radius;
  FaceRegion region;
  for (int level = start_level; level >= 0; --level) {
    const bool first = level == start_level;
    if (!first && !s.options.refit_region) {
      s.run_level(s.pyramid, level);
      continue;
    }
    if (!first) {
      s.map_state(1.0 / region.scale, -region.offset / region.scale);  // back to image pixels
      c = Eigen::Vector2d(s.shape.col(0).mean(), s.shape.col(1).mean());
      double r2 = 0;
      for (Eigen::Index i = 0; i < s.n; ++i) {
        r2 += (s.shape(i, 0) - c.x()) * (s.shape(i, 0) - c.x()) + (s.shape(i, 1) - c.y()) * (s.shape(i, 1) - c.y());
      }
      r = std::sqrt(r2 / static_cast<double>(s.n));
    }
    Result<FaceRegion> got = extract_face_region(image, c, r, s.model->face_radius, s.region_scratch, s.region_image);
    if (!got) return got.error();
    region = *got;
    Status p = rebuild_pyramid(s.region_image, levels, s.pyramid);
    if (!p) return p.error();
    if (first) {
      for (Eigen::Index i = 0; i < s.n; ++i) {
        s.shape(i, 0) = region.scale * s.shape(i, 0) + region.offset.x();
        s.shape(i, 1) = region.scale * s.shape(i, 1) + region.offset.y();
      }
      if (!s.begin(s.shape)) return Error(ErrorKind::kInvalid, "Searcher", "start", "all points coincide (zero size)");
    } else {
      s.map_state(region.scale, region.offset);
    }
    s.run_level(s.pyramid, level);
  }
  s.finish(s.pyramid);
  FitResult& out = s.result;
  for (Eigen::Index i = 0; i < s.n; ++i) {
    out.shape(i, 0) = (out.shape(i, 0) - region.offset.x()) / region.scale;
    out.shape(i, 1) = (out.shape(i, 1) - region.offset.y()) / region.scale;
  }
  out.pose = region.as_similarity().inverse() * out.pose;
  return Ok{};
}

Status Searcher::fit(const cv::Mat& image, const FaceBox& box) {
  if (!(box.width > 0) || !(box.height > 0) || !std::isfinite(box.x) || !std::isfinite(box.y)) {
    return Error(ErrorKind::kInvalid, "Searcher::fit", "box",
                 "expected a finite box of positive size, found width " + std::to_string(box.width) + " height " + std::to_string(box.height));
  }
  State& s = *state_;
  // The mean placed in the box (place_in_box, without its allocation).
  const numerics::Similarity2d pose = box_pose(s.model->box, box);
  const Eigen::VectorXd& mean = s.model->shape.mean;
  for (Eigen::Index i = 0; i < s.n; ++i) {
    s.shape(i, 0) = pose.a * mean[2 * i] - pose.b * mean[2 * i + 1] + pose.t.x();
    s.shape(i, 1) = pose.b * mean[2 * i] + pose.a * mean[2 * i + 1] + pose.t.y();
  }
  Status r = s.cascade ? run_cascade(image, s.shape, 0) : search_region(image, pose.t, pose.scale(), s.options.start_level);
  if (!r) return r.error().with_source("Searcher::fit");
  return Ok{};
}

Status Searcher::fit_from(const cv::Mat& image, const Eigen::MatrixX2d& previous) {
  State& s = *state_;
  if (previous.rows() != s.n || !previous.allFinite()) {
    return Error(ErrorKind::kInvalid, "Searcher::fit_from", "previous", "expected " + num(s.n) + " finite points, found " + num(previous.rows()));
  }
  if (s.cascade) {
    s.tracking = true;
    Status r = run_cascade(image, previous, s.options.tracking_start_stage);
    s.tracking = false;
    if (!r) return r.error().with_source("Searcher::fit_from");
    return Ok{};
  }
  s.shape = previous;  // same size: no allocation; also safe when previous is result().shape
  double cx = 0, cy = 0;
  for (Eigen::Index i = 0; i < s.n; ++i) cx += s.shape(i, 0), cy += s.shape(i, 1);
  cx /= static_cast<double>(s.n), cy /= static_cast<double>(s.n);
  double r2 = 0;
  for (Eigen::Index i = 0; i < s.n; ++i) r2 += (s.shape(i, 0) - cx) * (s.shape(i, 0) - cx) + (s.shape(i, 1) - cy) * (s.shape(i, 1) - cy);
  const double radius = std::sqrt(r2 / static_cast<double>(s.n));
  Status r = search_region(image, Eigen::Vector2d(cx, cy), radius, s.options.tracking_start_level);
  if (!r) return r.error().with_source("Searcher::fit_from");
  return Ok{};
}

Result<FitResult> fit(const AsmModel& model, const cv::Mat& image, const FaceBox& box, const SearchOptions& options) {
  Result<Searcher> s = Searcher::create(model, options);
  if (!s) return s.error();
  Status ok = s->fit(image, box);
  if (!ok) return ok.error();
  return s->result();
}

Result<FitResult> fit_from(const AsmModel& model, const cv::Mat& image, const Eigen::MatrixX2d& previous, const SearchOptions& options) {
  Result<Searcher> s = Searcher::create(model, options);
  if (!s) return s.error();
  Status ok = s->fit_from(image, previous);
  if (!ok) return ok.error();
  return s->result();
}

}  // namespace avateer::asm_core
