// The dlib landmark source (landmark_source.h): the only tracker file that includes dlib (its shape
// predictor; the face detector is asm-core's, asm_core/detect.h, so that dlib's HOG detector and
// its upsampling rule live in one place).
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/serialize.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "avateer/tracker/landmark_source.h"

namespace avateer::tracker {
namespace {

constexpr const char* kName = "dlib 68-point predictor";
constexpr double kSmallFacePx = 80;

// Where a detection box sits relative to its shape's bounds: the box centre is the bounds' centre
// + offset * bounds width, and its side is side * bounds width. Learned at each detection, used
// to place the predictor's box on the previous shape when tracking.
struct BoxRule {
  double offset_x = 0, offset_y = -0.05, side = 1.0;  // until the first detection: about dlib's habit
};

class DlibSource final : public LandmarkSource {
 public:
  DlibSource(dlib::shape_predictor sp, asm_core::FaceDetector detector) : sp_(std::move(sp)), detector_(std::move(detector)) {}

  Result<std::vector<FaceBox>> detect(const cv::Mat& bgr) override {
    if (bgr.type() != CV_8UC3) return Error(ErrorKind::kInvalid, kName, "image", "expected 8-bit BGR");
    return detector_.detect(bgr);  // dlib's HOG detector with asm-core's upsampling rule, largest first
  }

  Result<SourceFit> fit(const cv::Mat& bgr, const FaceBox& box) override {
    auto f = predict(bgr, box);
    if (!f) return f;
    // Learn where this detector's box sits on the shape, for tracking.
    const FaceBox b = asm_core::shape_bounds(f->points68);
    if (b.width > 1) {
      rule_.offset_x = (box.centre().x() - b.centre().x()) / b.width;
      rule_.offset_y = (box.centre().y() - b.centre().y()) / b.width;
      rule_.side = box.width / b.width;
    }
    return f;
  }

  Result<SourceFit> track(const cv::Mat& bgr, const SourceFit& previous) override {
    if (previous.points68.rows() != 68) return Error(ErrorKind::kInvalid, kName, "previous", "expected 68 previous points");
    const FaceBox b = asm_core::shape_bounds(previous.points68);
    const double side = rule_.side * b.width;
    const Eigen::Vector2d c = b.centre() + Eigen::Vector2d(rule_.offset_x, rule_.offset_y) * b.width;
    return predict(bgr, {c.x() - side / 2, c.y() - side / 2, side, side});
  }

  std::string name() const override { return kName; }
  int dense_count() const override { return 0; }

 private:
  Result<SourceFit> predict(const cv::Mat& bgr, const FaceBox& box) {
    if (bgr.type() != CV_8UC3) return Error(ErrorKind::kInvalid, kName, "image", "expected 8-bit BGR");
    if (!(box.width > 0 && box.height > 0) || !std::isfinite(box.x) || !std::isfinite(box.y)) {
      return Error(ErrorKind::kInvalid, kName, "box", "expected a finite box of positive size");
    }
    // The predictor was trained on faces of about 80 px and more: a smaller face is predicted on
    // a 2x copy of the region around it (cv::resize by 2 puts pixel centre x2 of the copy at
    // (x2 + 0.5) / 2 - 0.5 of the original). A box partly outside the image still gives points
    // (dlib samples with clamping); the tracker's quality test decides.
    const bool upscale = box.width < kSmallFacePx;
    cv::Mat image = bgr;
    Eigen::Vector2d origin(0, 0);
    double scale = 1.0;
    if (upscale) {
      const cv::Rect region = cv::Rect(static_cast<int>(std::floor(box.x - box.width)), static_cast<int>(std::floor(box.y - box.height)),
                                       static_cast<int>(std::ceil(3 * box.width)), static_cast<int>(std::ceil(3 * box.height))) &
                              cv::Rect(0, 0, bgr.cols, bgr.rows);
      if (region.width < 2 || region.height < 2) return Error(ErrorKind::kInvalid, kName, "box", "the box is outside the image");
      cv::resize(bgr(region), upscaled_, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
      image = upscaled_;
      origin = Eigen::Vector2d(region.x, region.y);
      scale = 2.0;
    }
    const double x0 = (box.x - origin.x()) * scale, y0 = (box.y - origin.y()) * scale;
    const dlib::rectangle r(std::lround(x0), std::lround(y0), std::lround(x0 + box.width * scale) - 1, std::lround(y0 + box.height * scale) - 1);
    const dlib::full_object_detection shape = sp_(dlib::cv_image<dlib::bgr_pixel>(image), r);
    if (shape.num_parts() != 68) return Error(ErrorKind::kInvalid, kName, "num_parts", "the predictor gave no 68 points");
    SourceFit f;
    f.box = box;
    f.points68.resize(68, 2);
    const double offset = upscale ? -0.25 : 0.0;
    for (unsigned long i = 0; i < 68; ++i) {
      f.points68.row(static_cast<Eigen::Index>(i)) << shape.part(i).x() / scale + offset + origin.x(),
          shape.part(i).y() / scale + offset + origin.y();
    }
    f.quality = std::numeric_limits<double>::quiet_NaN();
    return f;
  }

  dlib::shape_predictor sp_;
  asm_core::FaceDetector detector_;
  BoxRule rule_;
  cv::Mat upscaled_;
};

}  // namespace

Result<std::unique_ptr<LandmarkSource>> dlib_landmark_source(const std::filesystem::path& predictor) {
  dlib::shape_predictor sp;
  try {
    dlib::deserialize(predictor.string()) >> sp;
  } catch (const std::exception& e) {
    return Error(ErrorKind::kIo, predictor.string(), "predictor", std::string("cannot load dlib's shape predictor: ") + e.what());
  }
  if (sp.num_parts() != 68) return Error(ErrorKind::kInvalid, predictor.string(), "num_parts", "expected a 68-point predictor");
  auto detector = asm_core::FaceDetector::load();  // DetectOptions{}: dlib's HOG detector, the default rule
  if (!detector) return detector.error();
  return std::unique_ptr<LandmarkSource>(new DlibSource(std::move(sp), std::move(detector).value()));
}

}  // namespace avateer::tracker
