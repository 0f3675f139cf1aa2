// The grey pyramid and bilinear sampling (profile.h).
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avateer/asm_core/profile.h"

namespace avateer::asm_core {

double level_scale(int level) { return 1.0 / static_cast<double>(1 << level); }

Status rebuild_pyramid(const cv::Mat& image, int level_count, Pyramid& pyramid) {
  auto invalid = [](const std::string& field, const std::string& what) {
    return Error(ErrorKind::kInvalid, "build_pyramid", field, what);
  };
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

double sample_bilinear(const cv::Mat& m, double x, double y) {
  const int w = m.cols, h = m.rows;
  if (x < 0) x = 0;
  if (y < 0) y = 0;
  if (x > w - 1) x = w - 1;
  if (y > h - 1) y = h - 1;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = x0 + 1 < w ? x0 + 1 : x0, y1 = y0 + 1 < h ? y0 + 1 : y0;
  const double fx = x - x0, fy = y - y0;
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y1);
  const double top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const double bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

}  // namespace avateer::asm_core
