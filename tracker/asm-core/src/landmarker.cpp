// Landmarker (landmarker.h): the model, its detector and its searcher in one place.
#include "avateer/asm_core/landmarker.h"

#include <optional>
#include <utility>

namespace avateer::asm_core {

struct Landmarker::Impl {
  std::unique_ptr<AsmModel> model;  // stable address: the searcher refers to it
  FaceDetector detector;
  Searcher searcher;
  std::string note;
};

Landmarker::Landmarker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Landmarker::Landmarker(Landmarker&&) noexcept = default;
Landmarker& Landmarker::operator=(Landmarker&&) noexcept = default;
Landmarker::~Landmarker() = default;

Result<Landmarker> Landmarker::create(AsmModel model, DetectOptions detect, const SearchOptions& search) {
  auto owned = std::make_unique<AsmModel>(std::move(model));
  std::string note;
  if (std::optional<DetectOptions> own = options_for_detector(owned->box.detector, detect)) {
    detect = *own;
  } else {
    note = "the model's box placement was learned from shape bounds, not from a detector: using " + asm_core::detector_name(detect);
  }
  auto detector = FaceDetector::load(detect);
  if (!detector) return detector.error();
  auto searcher = Searcher::create(*owned, search);
  if (!searcher) return searcher.error();
  return Landmarker(std::make_unique<Impl>(Impl{std::move(owned), std::move(detector).value(), std::move(searcher).value(), note}));
}

Result<std::vector<FaceBox>> Landmarker::detect(const cv::Mat& image) { return impl_->detector.detect(image); }

Result<LandmarkedFace> Landmarker::fit(const cv::Mat& image, const FaceBox& box) {
  if (Status s = impl_->searcher.fit(image, box); !s) return s.error();
  LandmarkedFace f{box, impl_->searcher.result(), {}};
  f.points68 = points68(f.fit.shape);
  return f;
}

Result<LandmarkedFace> Landmarker::track(const cv::Mat& image, const Eigen::MatrixX2d& previous) {
  if (Status s = impl_->searcher.fit_from(image, previous); !s) return s.error();
  LandmarkedFace f{shape_bounds(impl_->searcher.result().shape), impl_->searcher.result(), {}};
  f.points68 = points68(f.fit.shape);
  return f;
}

Result<std::vector<LandmarkedFace>> Landmarker::find_faces(const cv::Mat& image) {
  auto boxes = detect(image);
  if (!boxes) return boxes.error();
  std::vector<LandmarkedFace> out;
  for (const FaceBox& b : *boxes) {
    auto f = fit(image, b);
    if (!f) return f.error();
    out.push_back(std::move(f).value());
  }
  return out;
}

Eigen::MatrixX2d Landmarker::points68(const Eigen::MatrixX2d& shape) const {
  const std::vector<int>& map = impl_->model->ibug68;
  if (map.size() != 68) return {};
  Eigen::MatrixX2d p(68, 2);
  for (int k = 0; k < 68; ++k) p.row(k) = shape.row(map[static_cast<std::size_t>(k)]);
  return p;
}

const AsmModel& Landmarker::model() const { return *impl_->model; }
const std::string& Landmarker::detector_note() const { return impl_->note; }
const std::string& Landmarker::detector_name() const { return impl_->detector.name(); }

}  // namespace avateer::asm_core
