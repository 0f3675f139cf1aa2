// The face region: the image resampled to the model's face size (profile.h).
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "avateer/asm_core/profile.h"

namespace avateer::asm_core {

int region_side(double face_radius) { return 2 * static_cast<int>(std::ceil(kRegionHalfSize * face_radius)) + 1; }

Eigen::MatrixX2d FaceRegion::to_region(const Eigen::MatrixX2d& s) const { return (s * scale).rowwise() + offset.transpose(); }

Eigen::MatrixX2d FaceRegion::to_image(const Eigen::MatrixX2d& s) const { return (s.rowwise() - offset.transpose()) / scale; }

Result<FaceRegion> extract_face_region(const cv::Mat& image, const Eigen::Vector2d& centre, double radius, double face_radius, RegionScratch& scratch,
                                       cv::Mat& region) {
  auto invalid = [](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "extract_face_region", field, what); };
  if (image.empty()) return invalid("image", "is empty");
  if (image.depth() != CV_8U) return invalid("image", "expected 8-bit pixels, found depth " + std::to_string(image.depth()));
  const int ch = image.channels();
  if (ch != 1 && ch != 3 && ch != 4) return invalid("image", "expected 1, 3 or 4 channels, found " + std::to_string(ch));
  if (!(radius > 0) || !std::isfinite(radius)) return invalid("radius", "expected a finite value > 0, found " + std::to_string(radius));
  if (!centre.allFinite()) return invalid("centre", "non-finite");
  if (!(face_radius > 0) || !std::isfinite(face_radius)) return invalid("face_radius", "expected > 0, found " + std::to_string(face_radius));
  const int side = region_side(face_radius);
  try {
    const cv::Mat* src = &image;
    if (ch != 1) {
      cv::cvtColor(image, scratch.grey, ch == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
      src = &scratch.grey;
    }
    double scale = face_radius / radius;  // region pixels per source pixel
    int octave = 0;
    // Sized once, before `src` may point into it: growing the vector inside the loop moved the
    // cv::Mat headers, so a face needing two or more halvings on a first call read freed memory
    // (OpenCV then said "pyrDown: Unsupported format", or "setSize" with several faces).
    if (scratch.octaves.size() < static_cast<std::size_t>(kMaxRegionOctaves)) scratch.octaves.resize(kMaxRegionOctaves);
    while (scale < 0.5 && octave < kMaxRegionOctaves && src->cols >= 16 && src->rows >= 16) {
      cv::pyrDown(*src, scratch.octaves[static_cast<std::size_t>(octave)]);
      src = &scratch.octaves[static_cast<std::size_t>(octave)];
      ++octave;
      scale *= 2;
    }
    // A point p of the image is p / 2^octave in src; the region's centre pixel is (side-1)/2.
    const double c = 0.5 * (side - 1);
    const double to_src = std::ldexp(1.0, -octave);
    const double tx = c - scale * centre.x() * to_src, ty = c - scale * centre.y() * to_src;
    const cv::Matx23d m(scale, 0, tx, 0, scale, ty);
    cv::warpAffine(*src, region, m, cv::Size(side, side), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    FaceRegion r;
    r.scale = scale * to_src;
    r.offset = Eigen::Vector2d(tx, ty);
    return r;
  } catch (const cv::Exception& e) {
    return invalid("image", std::string("OpenCV: ") + e.what());
  }
}

}  // namespace avateer::asm_core
