// dlib's HOG frontal face detector (detect.h, DetectorKind::kDlibHog), and the upsampling rule.
// The only file of the project that includes dlib's face detector: the tracker's dlib landmark
// source detects through FaceDetector.
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <exception>
#include <opencv2/imgproc.hpp>
#include <string>

#include "detect_backend.h"

namespace avateer::asm_core {
namespace {

// dlib's built-in model, decoded once per process: dlib::get_frontal_face_detector() decompresses
// it from an embedded string, about 0.9 s of CPU here, which every FaceDetector::load would pay
// again. The prototype is immutable once made (a C++ function-local static is initialised once,
// thread-safely); each detector works on its own copy (its scanner keeps scratch).
const dlib::frontal_face_detector& prototype() {
  static const dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  return detector;
}

class DlibHogDetector final : public DetectorBackend {
 public:
  explicit DlibHogDetector(const DetectOptions& options) : options_(options) {}

  Status load() {
    try {
      detector_ = prototype();  // dlib's built-in model, no file
    } catch (const std::exception& e) {
      return Error(ErrorKind::kIo, "FaceDetector::load", "dlib::get_frontal_face_detector", e.what());
    }
    return Ok{};
  }

  Result<std::vector<FaceBox>> detect(const cv::Mat& image, DetectPasses& passes) override {
    std::vector<FaceBox> boxes;
    try {
      // dlib takes grey (unsigned char) or BGR (bgr_pixel) views of OpenCV's pixels; BGRA is
      // converted to BGR.
      const cv::Mat* in = &image;
      if (image.channels() == 4) {
        cv::cvtColor(image, bgr_, cv::COLOR_BGRA2BGR);
        in = &bgr_;
      }
      const bool can_upsample = 2 * std::max(in->cols, in->rows) <= options_.max_upsampled_side;
      const bool small = std::min(in->cols, in->rows) < options_.upsample_below_side;
      bool at_1x = false, at_2x = false;
      switch (options_.upsampling) {
        case Upsampling::kNever: at_1x = true; break;
        case Upsampling::kAlways:
          at_2x = can_upsample;
          at_1x = !can_upsample;
          break;
        case Upsampling::kSmallOrMissed:
          at_2x = small && can_upsample;
          at_1x = !at_2x;
          break;
      }
      if (at_1x) {
        passes.at_1x = true;
        run(*in, 1.0, boxes);
        // kSmallOrMissed: a large image where 1x found nothing gets its 2x pass.
        at_2x = boxes.empty() && options_.upsampling == Upsampling::kSmallOrMissed && can_upsample;
      }
      if (at_2x) {
        passes.at_2x = true;
        cv::resize(*in, big_, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
        run(big_, 0.5, boxes);
      }
    } catch (const cv::Exception& e) {
      return Error(ErrorKind::kInvalid, "FaceDetector::detect", "image", std::string("OpenCV: ") + e.what());
    } catch (const std::exception& e) {  // dlib::error, std::bad_alloc
      return Error(ErrorKind::kInvalid, "FaceDetector::detect", "image", std::string("dlib's HOG detector: ") + e.what());
    }
    return boxes;
  }

 private:
  // Appends the faces of `image` scaled by `to_input` into the input's pixels. A dlib rectangle's
  // left/top are the first pixel's index and width() counts pixels; cv::resize by 2 puts pixel x2
  // of the copy at (x2 + 0.5) / 2 - 0.5 of the original, so the box's pixel edge x2 - 0.5 maps to
  // x2 / 2 - 0.5: halving left and width is exact.
  void run(const cv::Mat& image, double to_input, std::vector<FaceBox>& boxes) {
    found_.clear();
    if (image.channels() == 1) {
      detector_(dlib::cv_image<unsigned char>(image), found_, options_.hog_threshold);
    } else {
      detector_(dlib::cv_image<dlib::bgr_pixel>(image), found_, options_.hog_threshold);
    }
    for (const dlib::rect_detection& d : found_) {
      boxes.push_back({d.rect.left() * to_input, d.rect.top() * to_input, d.rect.width() * to_input, d.rect.height() * to_input});
    }
  }

  DetectOptions options_;
  dlib::frontal_face_detector detector_;
  std::vector<dlib::rect_detection> found_;
  cv::Mat bgr_, big_;
};

}  // namespace

Result<std::unique_ptr<DetectorBackend>> make_dlib_hog_detector(const DetectOptions& options) {
  auto d = std::make_unique<DlibHogDetector>(options);
  if (Status s = d->load(); !s) return s.error();
  return std::unique_ptr<DetectorBackend>(std::move(d));
}

}  // namespace avateer::asm_core
