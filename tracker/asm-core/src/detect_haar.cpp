// OpenCV's Haar-cascade face detector (detect.h, DetectorKind::kHaarCascade).
#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <system_error>

#include "detect_backend.h"

namespace avateer::asm_core {
namespace {

class HaarDetector final : public DetectorBackend {
 public:
  explicit HaarDetector(const DetectOptions& options) : options_(options) {}

  Status load() {
    const std::string path = options_.cascade.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(options_.cascade, ec)) {
      return Error(ErrorKind::kIo, path, "",
                   "Haar cascade file not found (Debian package opencv-data installs " + std::string(kDefaultCascadePath) + ")");
    }
    try {
      if (!cascade_.load(path) || cascade_.empty()) return Error(ErrorKind::kIo, path, "", "OpenCV could not load this file as a Haar cascade");
    } catch (const cv::Exception& e) {
      return Error(ErrorKind::kIo, path, "", std::string("OpenCV could not load this file as a Haar cascade: ") + e.what());
    }
    return Ok{};
  }

  Result<std::vector<FaceBox>> detect(const cv::Mat& image, DetectPasses& passes) override {
    std::vector<FaceBox> boxes;
    try {
      const int ch = image.channels();
      if (ch == 1) {
        grey_ = image;
      } else {
        cv::cvtColor(image, grey_, ch == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
      }
      const int longer = std::max(image.cols, image.rows);
      double shrink = 1.0;
      if (longer > options_.max_image_side) {
        shrink = static_cast<double>(options_.max_image_side) / longer;
        cv::resize(grey_, small_, cv::Size(), shrink, shrink, cv::INTER_AREA);
      } else {
        small_ = grey_.clone();
      }
      cv::equalizeHist(small_, small_);
      const int min_side = static_cast<int>(options_.min_face_fraction * std::min(small_.cols, small_.rows));
      hits_.clear();
      passes.at_1x = true;
      cascade_.detectMultiScale(small_, hits_, options_.scale_factor, options_.min_neighbours, 0, cv::Size(min_side, min_side));
      boxes.reserve(hits_.size());
      for (const cv::Rect& r : hits_) boxes.push_back({r.x / shrink, r.y / shrink, r.width / shrink, r.height / shrink});
    } catch (const cv::Exception& e) {
      return Error(ErrorKind::kInvalid, "FaceDetector::detect", "image", std::string("OpenCV: ") + e.what());
    }
    return boxes;
  }

 private:
  DetectOptions options_;
  cv::CascadeClassifier cascade_;
  cv::Mat grey_, small_;
  std::vector<cv::Rect> hits_;
};

}  // namespace

Result<std::unique_ptr<DetectorBackend>> make_haar_detector(const DetectOptions& options) {
  auto d = std::make_unique<HaarDetector>(options);
  if (Status s = d->load(); !s) return s.error();
  return std::unique_ptr<DetectorBackend>(std::move(d));
}

}  // namespace avateer::asm_core
