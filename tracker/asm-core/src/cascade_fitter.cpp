// The regression search's fitter: the state, the region of interest, the canvases (cascade.h).
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avateer/asm_core/cascade.h"
#include "search_conform.h"

namespace avateer::asm_core {

struct CascadeFitter::State {
  const AsmModel* model = nullptr;
  const RegressionCascade* cascade = nullptr;
  int rounds = 3;
  Eigen::Index n = 0, m = 0, descriptor_size = 0;
  std::vector<int> half_sides;  // per stage
  // The conform (search_conform.h).
  Eigen::VectorXd weights, limit;
  Eigen::LLT<Eigen::MatrixXd> llt;
  bool uniform = true;
  detail::ConformBuffers conform;  // start(); the state is conform.pose and conform.b
  Eigen::VectorXd suggested, u;
  // The whole shape, made from the state when asked (shape()).
  mutable Eigen::MatrixX2d shape;
  mutable bool shape_valid = false;
  Eigen::MatrixX2d features;  // K x 2: the feature landmarks at the current state, image pixels
  std::vector<float> phi;     // scratch for run_stage / quality_score
  // The off-face score of the descriptors the last stage read, while valid (see quality_score).
  double last_score = 0;
  bool last_score_valid = false;
  // The image.
  cv::Mat grey_roi, colour_scratch;
  Eigen::Vector2d roi_origin = Eigen::Vector2d::Zero();
  std::vector<cv::Mat> octaves;  // octaves[k - 1] = pyrDown^k(grey_roi)
  int octaves_ready = 0;
  cv::Mat canvas, gx, gy, magnitude, direction;

  const cv::Mat& octave(int k) {
    if (k <= 0) return grey_roi;
    while (octaves_ready < k) {
      const cv::Mat& from = octaves_ready == 0 ? grey_roi : octaves[static_cast<std::size_t>(octaves_ready - 1)];
      cv::pyrDown(from, octaves[static_cast<std::size_t>(octaves_ready)]);
      ++octaves_ready;
    }
    return octaves[static_cast<std::size_t>(k - 1)];
  }
  void make_shape() const {
    const ShapeModel& sm = model->shape;
    const numerics::Similarity2d& t = conform.pose;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double x = sm.mean[2 * i] + sm.eigenvectors.row(2 * i).dot(conform.b);
      const double y = sm.mean[2 * i + 1] + sm.eigenvectors.row(2 * i + 1).dot(conform.b);
      shape(i, 0) = t.a * x - t.b * y + t.t.x();
      shape(i, 1) = t.b * x + t.a * y + t.t.y();
    }
    shape_valid = true;
  }
  void place_features() {
    const ShapeModel& sm = model->shape;
    const numerics::Similarity2d& t = conform.pose;
    for (std::size_t k = 0; k < cascade->feature_landmarks.size(); ++k) {
      const Eigen::Index i = cascade->feature_landmarks[k];
      const double x = sm.mean[2 * i] + sm.eigenvectors.row(2 * i).dot(conform.b);
      const double y = sm.mean[2 * i + 1] + sm.eigenvectors.row(2 * i + 1).dot(conform.b);
      features(static_cast<Eigen::Index>(k), 0) = t.a * x - t.b * y + t.t.x();
      features(static_cast<Eigen::Index>(k), 1) = t.b * x + t.a * y + t.t.y();
    }
  }
  void state_changed() {
    shape_valid = false;
    last_score_valid = false;
  }
  void set_suggested(const Eigen::MatrixX2d& s) {
    for (Eigen::Index i = 0; i < n; ++i) suggested[2 * i] = s(i, 0), suggested[2 * i + 1] = s(i, 1);
  }
  detail::ConformInputs inputs() const { return {&model->shape, &weights, &limit, &llt, uniform}; }
};

namespace {
constexpr int kMaxOctaves = 8;
Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "CascadeFitter", field, what); }
}  // namespace

Result<CascadeFitter> CascadeFitter::create(const AsmModel& model, double clamp_sigmas, int conform_rounds) {
  if (!model.cascade) return invalid("model.cascade", "the model has no regression cascade");
  const RegressionCascade& c = *model.cascade;
  const Eigen::Index n = model.landmark_count();
  if (n < 2) return invalid("model.shape.mean", "expected N >= 2 landmarks");
  if (c.stages.empty()) return invalid("model.cascade.stages", "no stages");
  if (c.feature_landmarks.empty()) return invalid("model.cascade.feature_landmarks", "empty");
  for (int k : c.feature_landmarks) {
    if (k < 0 || k >= n) return invalid("model.cascade.feature_landmarks", "index " + std::to_string(k) + " out of range");
  }
  if (model.landmarks.weights.size() != n || !(model.landmarks.weights.array() > 0).all()) {
    return invalid("model.landmarks.weights", "expected " + std::to_string(n) + " values > 0");
  }
  if (conform_rounds < 1) return invalid("conform_rounds", "expected >= 1");
  auto s = std::make_unique<State>();
  s->model = &model;
  s->cascade = &c;
  s->rounds = conform_rounds;
  s->n = n;
  s->descriptor_size = static_cast<Eigen::Index>(c.feature_landmarks.size()) * c.hat.size();
  s->m = model.shape.mode_count();
  const Eigen::Index u = asm_core::update_count(model.shape);
  for (std::size_t k = 0; k < c.stages.size(); ++k) {
    const CascadeStage& st = c.stages[k];
    if (st.regressor.rows() != s->descriptor_size + 1 || st.regressor.cols() != u) {
      return invalid("model.cascade.stages[" + std::to_string(k) + "].regressor",
                     "expected " + std::to_string(s->descriptor_size + 1) + " x " + std::to_string(u) + ", found " +
                         std::to_string(st.regressor.rows()) + " x " + std::to_string(st.regressor.cols()));
    }
    if (!(st.frame_radius > 0) || !(st.patch_half > 0)) {
      return invalid("model.cascade.stages[" + std::to_string(k) + "]", "frame_radius and patch_half must be > 0");
    }
    s->half_sides.push_back(frame_half_side(model.shape, st));
  }
  s->weights = model.landmarks.weights;
  detail::prepare(model.shape, s->weights, clamp_sigmas > 0 ? clamp_sigmas : model.shape.clamp_sigmas, s->limit, s->llt, s->uniform);
  detail::resize_buffers(n, model.shape.mode_count(), s->conform);
  s->suggested.resize(2 * n);
  s->u.resize(u);
  s->shape.resize(n, 2);
  s->features.resize(static_cast<Eigen::Index>(c.feature_landmarks.size()), 2);
  s->phi.resize(static_cast<std::size_t>(s->descriptor_size));
  s->octaves.resize(kMaxOctaves);
  return CascadeFitter(std::move(s));
}

CascadeFitter::CascadeFitter(std::unique_ptr<State> s) : s_(std::move(s)) {}
CascadeFitter::CascadeFitter(CascadeFitter&&) noexcept = default;
CascadeFitter& CascadeFitter::operator=(CascadeFitter&&) noexcept = default;
CascadeFitter::~CascadeFitter() = default;

Status CascadeFitter::set_image(const cv::Mat& image, const Eigen::Vector2d& centre, double radius) {
  if (image.empty()) return invalid("image", "is empty");
  if (image.depth() != CV_8U) return invalid("image", "expected 8-bit pixels, found depth " + std::to_string(image.depth()));
  const int ch = image.channels();
  if (ch != 1 && ch != 3 && ch != 4) return invalid("image", "expected 1, 3 or 4 channels, found " + std::to_string(ch));
  if (!centre.allFinite()) return invalid("centre", "non-finite");
  if (!(radius > 0) || !std::isfinite(radius)) return invalid("radius", "expected a finite value > 0, found " + std::to_string(radius));
  State& s = *s_;
  const double half = kRoiHalfSize * radius;
  // The region, clipped to the image; at least one pixel (the nearest edge) when the face is outside.
  auto clip = [](double v, int hi) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi))); };
  int x0 = clip(std::floor(centre.x() - half), image.cols - 1), x1 = clip(std::ceil(centre.x() + half), image.cols - 1);
  int y0 = clip(std::floor(centre.y() - half), image.rows - 1), y1 = clip(std::ceil(centre.y() + half), image.rows - 1);
  try {
    const cv::Mat roi = image(cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1));
    if (ch == 1) {
      roi.copyTo(s.grey_roi);
    } else {
      cv::cvtColor(roi, s.grey_roi, ch == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    }
  } catch (const cv::Exception& e) {
    return invalid("image", std::string("OpenCV: ") + e.what());
  }
  s.roi_origin = Eigen::Vector2d(x0, y0);
  s.octaves_ready = 0;
  return Ok{};
}

bool CascadeFitter::start(const Eigen::MatrixX2d& shape) {
  State& s = *s_;
  if (shape.rows() != s.n || !shape.allFinite()) return false;
  s.set_suggested(shape);
  s.conform.b.setZero();
  if (!detail::conform(s.inputs(), s.suggested, s.rounds, s.conform)) return false;
  s.state_changed();
  return true;
}

void CascadeFitter::set_state(const numerics::Similarity2d& pose, const Eigen::VectorXd& b) {
  State& s = *s_;
  s.conform.pose = pose;
  s.conform.b = b;
  s.state_changed();
}

void CascadeFitter::describe(int stage, float* phi) {
  State& s = *s_;
  const RegressionCascade& c = *s.cascade;
  const CascadeStage& st = c.stages[static_cast<std::size_t>(stage)];
  const int half = s.half_sides[static_cast<std::size_t>(stage)];
  const int side = 2 * half + 1;
  const numerics::Similarity2d to_frame = image_to_frame(s.conform.pose, st, half);
  // frame = to_frame(roi_origin + 2^k q) for a pixel q of octave k (pyrDown keeps pixel centres:
  // p / 2^k, model.h). Halve while the frame would shrink the source by more than 2.
  int k = 0;
  double zoom = to_frame.scale();
  while (zoom < 0.5 && k < kMaxOctaves) {
    const cv::Mat& next = s.octave(k);
    if (next.cols < 16 || next.rows < 16) break;
    ++k;
    zoom *= 2;
  }
  const cv::Mat& src = s.octave(k);
  const double f = std::ldexp(1.0, k);
  const Eigen::Vector2d t = to_frame.t + to_frame.linear() * s.roi_origin;
  const cv::Matx23d m(to_frame.a * f, -to_frame.b * f, t.x(), to_frame.b * f, to_frame.a * f, t.y());
  cv::warpAffine(src, s.canvas, m, cv::Size(side, side), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Sobel(s.canvas, s.gx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(s.canvas, s.gy, CV_32F, 0, 1, 1, 0.5);
  cv::cartToPolar(s.gx, s.gy, s.magnitude, s.direction, false);
  const int d = c.hat.size();
  const double patch = st.patch_half * st.frame_radius;
  s.place_features();
  for (std::size_t j = 0; j < c.feature_landmarks.size(); ++j) {
    const Eigen::Index k = static_cast<Eigen::Index>(j);
    const Eigen::Vector2d p(to_frame.a * s.features(k, 0) - to_frame.b * s.features(k, 1) + to_frame.t.x(),
                            to_frame.b * s.features(k, 0) + to_frame.a * s.features(k, 1) + to_frame.t.y());
    hat_descriptor(s.magnitude, s.direction, c.hat, p, patch, phi + static_cast<std::ptrdiff_t>(j) * d);
  }
}

void CascadeFitter::update(const Eigen::VectorXd& u) {
  State& s = *s_;
  const numerics::Similarity2d step = update_similarity(u);
  const numerics::Similarity2d pose = s.conform.pose * step;
  if (pose.scale() > 0 && std::isfinite(pose.a) && std::isfinite(pose.b) && pose.t.allFinite()) s.conform.pose = pose;
  for (Eigen::Index k = 0; k < s.m; ++k) {
    const double v = s.conform.b[k] + u[4 + k];
    if (std::isfinite(v)) s.conform.b[k] = std::clamp(v, -s.limit[k], s.limit[k]);
  }
  s.state_changed();
}

void CascadeFitter::run_stage(int stage) {
  State& s = *s_;
  describe(stage, s.phi.data());
  regress_update(s.cascade->stages[static_cast<std::size_t>(stage)], s.phi.data(), s.descriptor_size, s.u);
  update(s.u);
  if (stage == stage_count() - 1 && s.cascade->quality_weights.size() != 0) {
    s.last_score = asm_core::quality_score(*s.cascade, s.phi.data(), s.descriptor_size);
    s.last_score_valid = true;
  }
}

void CascadeFitter::run(int first) {
  for (int k = std::max(0, first); k < stage_count(); ++k) run_stage(k);
}

double CascadeFitter::quality_score() {
  State& s = *s_;
  if (s.cascade->quality_weights.size() == 0) return 0;
  if (s.last_score_valid) return s.last_score;
  describe(stage_count() - 1, s.phi.data());
  return asm_core::quality_score(*s.cascade, s.phi.data(), s.descriptor_size);
}

double CascadeFitter::quality() {
  if (s_->cascade->quality_weights.size() == 0) return 1.0;
  return quality_of_score(quality_score());
}

const numerics::Similarity2d& CascadeFitter::pose() const { return s_->conform.pose; }
const Eigen::VectorXd& CascadeFitter::b() const { return s_->conform.b; }
const Eigen::MatrixX2d& CascadeFitter::shape() const {
  if (!s_->shape_valid) s_->make_shape();
  return s_->shape;
}
int CascadeFitter::stage_count() const { return static_cast<int>(s_->cascade->stages.size()); }
Eigen::Index CascadeFitter::descriptor_size() const { return s_->descriptor_size; }
Eigen::Index CascadeFitter::update_count() const { return 4 + s_->m; }
const cv::Mat& CascadeFitter::canvas() const { return s_->canvas; }

}  // namespace avateer::asm_core
