// The avateer-model landmark source (landmark_source.h), and LandmarkSource::find_faces.
#include <string>
#include <utility>

#include "avateer/asm_core/landmarker.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/tracker/landmark_source.h"

namespace avateer::tracker {
namespace {

class AsmSource final : public LandmarkSource {
 public:
  AsmSource(asm_core::Landmarker lm, std::string name) : lm_(std::move(lm)), name_(std::move(name)) {
    const int n = lm_.model().shape.landmark_count();
    dense_ = n > 68 ? static_cast<int>(n) : 0;
  }

  Result<std::vector<FaceBox>> detect(const cv::Mat& bgr) override {
    if (bgr.type() != CV_8UC3) return Error(ErrorKind::kInvalid, name_, "image", "expected 8-bit BGR");
    return lm_.detect(bgr);
  }
  Result<SourceFit> fit(const cv::Mat& bgr, const FaceBox& box) override {
    if (bgr.type() != CV_8UC3) return Error(ErrorKind::kInvalid, name_, "image", "expected 8-bit BGR");
    auto f = lm_.fit(bgr, box);
    if (!f) return f.error();
    return to_fit(*f);
  }
  Result<SourceFit> track(const cv::Mat& bgr, const SourceFit& previous) override {
    if (bgr.type() != CV_8UC3) return Error(ErrorKind::kInvalid, name_, "image", "expected 8-bit BGR");
    const Eigen::MatrixX2d& from = dense_ > 0 ? previous.dense : previous.points68;
    if (from.rows() != lm_.model().shape.landmark_count()) {
      return Error(
          ErrorKind::kInvalid, name_, "previous",
          "the previous fit has " + std::to_string(from.rows()) + " points, the model " + std::to_string(lm_.model().shape.landmark_count()));
    }
    auto f = lm_.track(bgr, from);
    if (!f) return f.error();
    return to_fit(*f);
  }
  std::string name() const override { return name_; }
  int dense_count() const override { return dense_; }

 private:
  SourceFit to_fit(const asm_core::LandmarkedFace& f) const {
    SourceFit s;
    s.box = f.box;
    s.points68 = f.points68;
    if (dense_ > 0) s.dense = f.fit.shape;
    s.quality = f.fit.quality;
    return s;
  }
  asm_core::Landmarker lm_;
  std::string name_;
  int dense_ = 0;
};

}  // namespace

Result<std::vector<Eigen::MatrixX2d>> LandmarkSource::find_faces(const cv::Mat& bgr) {
  auto boxes = detect(bgr);
  if (!boxes) return boxes.error();
  std::vector<Eigen::MatrixX2d> out;
  for (const FaceBox& b : *boxes) {
    auto f = fit(bgr, b);
    if (!f) return f.error();
    if (f->points68.rows() == 68) out.push_back(std::move(f->points68));
  }
  return out;
}

asm_core::SearchOptions live_search_options() {
  asm_core::SearchOptions o;
  o.search_stride = 4;
  o.max_iterations = 3;
  return o;
}

Result<std::unique_ptr<LandmarkSource>> asm_landmark_source(const std::filesystem::path& model, const asm_core::SearchOptions& search) {
  auto m = asm_core::read_model(model);
  if (!m) return m.error();
  if (m->ibug68.size() != 68) return Error(ErrorKind::kInvalid, model.string(), "ibug68", "the model has no 68-point correspondence");
  const int n = m->shape.landmark_count();
  auto lm = asm_core::Landmarker::create(std::move(m).value(), {}, search);
  if (!lm) return lm.error();
  return std::unique_ptr<LandmarkSource>(
      new AsmSource(std::move(lm).value(), "avateer model " + model.filename().string() + " (" + std::to_string(n) + " landmarks)"));
}

}  // namespace avateer::tracker
