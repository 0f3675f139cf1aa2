// FaceTracker (face_tracker.h): detect or track, densify, score, filter, head pose and weights.
#include "avateer/tracker/face_tracker.h"

#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "appearance_check.h"
#include "avateer/blendshapes/expression_weights.h"
#include "avateer/data_schema/names.h"
#include "avateer/tracker/head_pose.h"
#include "avateer/tracker/sparse_to_dense.h"

namespace avateer::tracker {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// A fit with its dense landmarks and step 3's quality.
struct Candidate {
  SourceFit fit;
  Eigen::MatrixX2d dense;
  double quality = 0;
  double iod = 0;
  detail::Appearance appearance;
  face::Weights identity;  // a cold template fit's anthropometric weights (sparse sources)
};

}  // namespace

double inter_ocular_px(const Eigen::MatrixX2d& points68) {
  if (points68.rows() != 68) return 0;
  return (points68.row(36) - points68.row(45)).norm();
}

struct FaceTracker::Impl {
  std::unique_ptr<LandmarkSource> source;
  const face::FaceTemplate* t = nullptr;
  TrackerOptions options;
  std::optional<SparseToDense> densify;  // sparse sources only
  LandmarkFilter filter;
  StabilisedLandmarkFilter stabilised{numerics::OneEuroParams{}, numerics::OneEuroParams{}};
  PoseTarget target;
  face::ExpressionBasis basis;
  std::vector<int> ibug68;
  std::optional<detail::AppearanceCheck> appearance;

  std::optional<Candidate> previous;  // the last frame's kept fit (raw)
  std::optional<schema::Pose> previous_pose;
  Eigen::VectorXd previous_weights;
  bool ever_found = false;
  bool searching = false;     // the last frame had no face, after one had been found
  int width = 0, height = 0;  // the last frame's size
  TrackerStats stats;

  // The pose target and the expression basis of the template shaped by `identity`.
  Status use_identity(const face::Weights& identity) {
    if (options.head_pose) {
      auto target_ = pose_target(*t, identity);
      if (!target_) return target_.error();
      target = std::move(target_).value();
    }
    if (options.expressions) {
      auto basis_ = face::make_expression_basis(*t, identity);
      if (!basis_) return basis_.error();
      basis = std::move(basis_).value();
    }
    return Ok{};
  }

  // Forget the face: after a frame without one, or when the frame size changes.
  void forget() {
    previous.reset();
    previous_pose.reset();
    previous_weights.resize(0);
    filter.reset();
    stabilised.reset();
    if (densify) densify->reset();
  }

  Result<Candidate> evaluate(const cv::Mat& image, SourceFit fit) {
    Candidate c;
    if (densify) {
      auto d = densify->fit(fit.points68, image.cols, image.rows);
      if (!d) return d.error();
      if (d->cold) {
        for (const auto& b : t->manifest.blendshapes) {
          if (b.group != schema::BlendshapeGroup::kAnthropometric) continue;
          if (auto w = d->weights.find(b.name); w != d->weights.end()) c.identity[w->first] = w->second;
        }
      }
      c.dense = std::move(d->landmarks);
      c.iod = inter_ocular_px(fit.points68);
      const double r = d->fit_rms_px / (kFitRmsScale * std::max(c.iod, 1.0));
      c.quality = std::isfinite(fit.quality) ? fit.quality : std::exp(-r * r);
    } else {
      c.dense = fit.dense;
      c.iod = inter_ocular_px(fit.points68);
      c.quality = std::isfinite(fit.quality) ? fit.quality : 0.0;
    }
    c.appearance = appearance->measure(image, fit.points68);
    c.fit = std::move(fit);
    return c;
  }

  // tracked: the candidate was tracked from the previous frame (else: fitted after a detection,
  // when the appearance has no reference to compare with yet).
  bool acceptable(const Candidate& c, const cv::Mat& image, bool tracked) const {
    if (!(c.quality >= options.min_quality) || !(c.iod > 1)) return false;
    if (!(c.appearance.contrast >= options.min_contrast)) return false;
    if (tracked && !(c.appearance.similarity >= options.min_similarity)) return false;
    if (previous && previous->iod > 0 && std::abs(c.iod / previous->iod - 1.0) > options.max_size_change) return false;
    const Eigen::RowVector2d centre = c.fit.points68.colwise().mean();
    return centre.x() >= 0 && centre.y() >= 0 && centre.x() <= image.cols - 1 && centre.y() <= image.rows - 1;
  }
};

FaceTracker::FaceTracker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FaceTracker::FaceTracker(FaceTracker&&) noexcept = default;
FaceTracker& FaceTracker::operator=(FaceTracker&&) noexcept = default;
FaceTracker::~FaceTracker() = default;

Result<FaceTracker> FaceTracker::create(std::unique_ptr<LandmarkSource> source, const face::FaceTemplate& t, const TrackerOptions& options) {
  auto bad = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "face tracker", field, what); };
  if (!source) return bad("source", "no landmark source");
  if (Status s = validate(options.filter); !s) return bad("options.filter." + s.error().field(), s.error().what());
  if (Status s = validate(options.head_filter); !s) return bad("options.head_filter." + s.error().field(), s.error().what());
  if (!(options.min_quality >= 0 && options.min_quality <= 1)) return bad("options.min_quality", "expected 0..1");
  if (!(options.max_size_change > 0) || !std::isfinite(options.max_size_change)) return bad("options.max_size_change", "expected a finite value > 0");
  if (!(options.min_contrast >= 0) || !std::isfinite(options.min_contrast)) return bad("options.min_contrast", "expected a finite value >= 0");
  if (!(options.min_similarity >= -1 && options.min_similarity <= 1)) return bad("options.min_similarity", "expected -1..1");
  if (options.expressions && !options.head_pose) return bad("options.expressions", "the expression weights need the head pose");
  if (Status s = validate_extra_weights(options.extra_weights); !s) return s.error();
  if (t.manifest.ibug68.size() != 68) return bad("template.ibug68", "the template has no 68-point correspondence");
  auto impl = std::make_unique<Impl>();
  const int n = t.vertex_count();
  if (source->dense_count() != 0 && source->dense_count() != n) {
    return bad("source", source->name() + " gives " + std::to_string(source->dense_count()) + " landmarks, the template " + t.manifest.id + " has " +
                             std::to_string(n) + " vertices");
  }
  if (source->dense_count() == 0) impl->densify.emplace(t);
  impl->source = std::move(source);
  impl->t = &t;
  impl->options = options;
  impl->filter = LandmarkFilter(options.filter);
  impl->stabilised = StabilisedLandmarkFilter(options.head_filter, options.filter);
  impl->ibug68.assign(t.manifest.ibug68.begin(), t.manifest.ibug68.end());
  auto appearance = detail::AppearanceCheck::create(t);
  if (!appearance) return appearance.error();
  impl->appearance.emplace(std::move(appearance).value());
  if (options.head_pose) {
    auto target = pose_target(t);
    if (!target) return target.error();
    impl->target = std::move(target).value();
  }
  if (options.expressions) {
    auto basis = face::make_expression_basis(t);
    if (!basis) return basis.error();
    impl->basis = std::move(basis).value();
  }
  return FaceTracker(std::move(impl));
}

Result<TrackedFace> FaceTracker::step(const Frame& frame) {
  Impl& s = *impl_;
  const cv::Mat& image = frame.image;
  if (image.empty() || image.type() != CV_8UC3) {
    return Error(ErrorKind::kInvalid, "face tracker", "frame " + std::to_string(frame.index), "expected an 8-bit BGR image");
  }
  TrackedFace out;
  out.index = frame.index;
  out.capture_time_ns = frame.capture_time_ns;
  out.width = image.cols;
  out.height = image.rows;
  ++s.stats.frames;
  if (image.cols != s.width || image.rows != s.height) {
    s.forget();
    s.width = image.cols;
    s.height = image.rows;
  }

  // Steps 1-3.
  std::optional<Candidate> kept;
  if (s.previous) {
    const auto t0 = std::chrono::steady_clock::now();
    auto f = s.source->track(image, s.previous->fit);
    if (!f) return f.error();
    auto c = s.evaluate(image, std::move(f).value());
    if (!c) return c.error();
    out.fit_ms = ms_since(t0);
    out.fitted = true;
    if (s.acceptable(*c, image, true)) {
      kept = std::move(c).value();
    } else {
      out.lost = true;
      ++s.stats.losses;
      out.quality = c->quality;
      out.contrast = c->appearance.contrast;
      out.similarity = c->appearance.similarity;
    }
  }
  if (!kept) {
    const auto t0 = std::chrono::steady_clock::now();
    auto boxes = s.source->detect(image);
    if (!boxes) return boxes.error();
    out.detect_ms = ms_since(t0);
    ++s.stats.detections;
    const bool after_loss = out.lost || s.searching;
    s.previous.reset();  // the size test does not apply to a new detection
    if (!boxes->empty()) {
      const auto t1 = std::chrono::steady_clock::now();
      if (s.densify) s.densify->reset();
      auto f = s.source->fit(image, boxes->front());
      if (!f) return f.error();
      auto c = s.evaluate(image, std::move(f).value());
      if (!c) return c.error();
      out.fit_ms += ms_since(t1);
      out.fitted = true;
      out.detected = true;
      if (s.acceptable(*c, image, false)) {
        kept = std::move(c).value();
        if (after_loss) ++s.stats.redetections;
      } else {
        out.quality = c->quality;
      }
    }
  }
  if (out.fitted) s.stats.fit_ms.push_back(out.fit_ms);
  if (!kept) {
    ++s.stats.not_found;
    s.searching = s.ever_found;
    s.forget();
    return out;
  }
  s.searching = false;
  if (out.detected) {  // a new start: the old trajectory says nothing about this face
    s.filter.reset();
    s.stabilised.reset();
    s.previous_pose.reset();
    // A sparse source's cold fit found this person's proportions: pose and weigh against that
    // face, not the template's mean one, so that identity does not read as expression.
    if (s.densify && (s.options.head_pose || s.options.expressions)) {
      if (Status st = s.use_identity(kept->identity); !st) return st.error();
    }
  }
  out.found = true;
  ++s.stats.found;
  s.ever_found = true;
  out.quality = kept->quality;
  out.contrast = kept->appearance.contrast;
  out.similarity = kept->appearance.similarity;
  s.appearance->accept(out.detected);
  out.raw = kept->dense;

  // Step 4.
  if (!s.options.filter_enabled)
    out.landmarks = out.raw;
  else if (s.options.stabilise)
    out.landmarks = s.stabilised.filter(out.raw, frame.capture_time_ns, kept->iod);
  else
    out.landmarks = s.filter.filter(out.raw, frame.capture_time_ns, kept->iod);
  out.points68.resize(68, 2);
  for (int k = 0; k < 68; ++k) out.points68.row(k) = out.landmarks.row(s.ibug68[static_cast<std::size_t>(k)]);
  s.previous = std::move(kept);

  // Step 5.
  if (s.options.head_pose) {
    const auto t0 = std::chrono::steady_clock::now();
    const schema::Camera camera = default_camera(out.width, out.height);
    HeadPoseOptions po;
    po.initial_pose = s.previous_pose;
    // A pose the solver cannot give (or one that puts the face behind the camera) leaves this
    // frame without a pose and weights; it is not an error of the run.
    auto pose = estimate_head_pose(s.target, out.landmarks, camera, po);
    if (pose && pose->behind_camera == 0) {
      out.pose = pose->pose;
      out.head_pose = pose->head_pose;
      out.pose_rms_px = pose->rms_px;
      s.previous_pose = pose->pose;
      if (s.options.expressions) {
        face::ExpressionOptions eo;
        if (s.previous_weights.size() == s.basis.shape_count()) eo.initial = s.previous_weights;
        auto w = face::solve_expression_weights(s.basis, out.landmarks, pose->pose, camera, eo);
        if (w) {
          s.previous_weights = w->values;
          out.weights = w->named_weights();
        } else {
          s.previous_weights.resize(0);
        }
      }
    } else {
      s.previous_pose.reset();
      s.previous_weights.resize(0);
      ++s.stats.pose_failures;
    }
    out.solve_ms = ms_since(t0);
  }
  out.weights.insert(out.weights.end(), s.options.extra_weights.begin(), s.options.extra_weights.end());
  return out;
}

Status validate_extra_weights(const std::vector<schema::NamedWeight>& weights) {
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const std::string field = "extra_weights[" + std::to_string(i) + "]";
    if (!schema::is_valid_blendshape_name(weights[i].name))
      return Error(ErrorKind::kInvalid, "face tracker", field + ".name", "\"" + weights[i].name + "\" is not a valid blendshape name");
    if (!std::isfinite(weights[i].value) || std::abs(weights[i].value) > 100)
      return Error(ErrorKind::kInvalid, "face tracker", field + ".value", "expected a finite weight within [-100, 100]");
  }
  return Ok{};
}

Status FaceTracker::set_extra_weights(std::vector<schema::NamedWeight> weights) {
  if (Status s = validate_extra_weights(weights); !s) return s;
  impl_->options.extra_weights = std::move(weights);
  return Ok{};
}
const TrackerStats& FaceTracker::stats() const { return impl_->stats; }
const LandmarkSource& FaceTracker::source() const { return *impl_->source; }
const TrackerOptions& FaceTracker::options() const { return impl_->options; }

}  // namespace avateer::tracker
