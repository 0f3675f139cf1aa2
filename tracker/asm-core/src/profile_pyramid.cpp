// The grey pyramid and bilinear sampling (profile.h).
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avateer/asm_core/profile.h"
#include "bilinear.h"

namespace avateer::asm_core {

double level_scale(int level) { return 1.0 / static_cast<double>(1 << level); }

Status rebuild_pyramid(const cv::Mat& image, int level_count, Pyramid& pyramid) {
  auto invalid = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "build_pyramid", field, what); };
  if (image.empty()) return invalid("image", "is empty");
  if (level_count < 1) return invalid("level_count", "expected >= 1, found " + std::to_string(level_count));
  const int channels = image.channels();
  if (channels != 1 && channels != 3 && channels != 4) {
    return invalid("image", "expected 1, 3 or 4 channels, found " + std::to_string(channels));
  }
  const int depth = image.depth();
  if (depth != CV_8U && depth != CV_16U && depth != CV_32F) {
    return invalid("image", "expected depth CV_8U, CV_16U or CV_32F, found " + std::to_string(depth));
  }
  try {
    pyramid.levels.resize(static_cast<std::size_t>(level_count));
    cv::Mat& base = pyramid.levels[0];
    if (channels == 1) {
      image.convertTo(base, CV_32F);
    } else {
      // Grey in the source depth, then float.
      cv::cvtColor(image, pyramid.grey_scratch, channels == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
      pyramid.grey_scratch.convertTo(base, CV_32F);
    }
    for (int l = 1; l < level_count; ++l) {
      cv::pyrDown(pyramid.levels[static_cast<std::size_t>(l - 1)], pyramid.levels[static_cast<std::size_t>(l)]);
    }
  } catch (const cv::Exception& e) {
    return Error(ErrorKind::kInvalid, "build_pyramid", "image", std::string("OpenCV: ") + e.what());
  }
  return Ok{};
}

Result<Pyramid> build_pyramid(const cv::Mat& image, int level_count) {
  Pyramid p;
  Status s = rebuild_pyramid(image, level_count, p);
  if (!s) return s.error();
  return p;
}

double sample_bilinear(const cv::Mat& m, double x, double y) { return detail::bilinear_at(m.ptr<float>(0), m.step1(), m.cols, m.rows, x, y); }

}  // namespace avateer::asm_core
