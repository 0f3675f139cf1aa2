// The only file that includes dlib (see dlib_peer.h).
#include "dlib_peer.h"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/serialize.h>

#include <cmath>
#include <string>

namespace avateer::bench {

namespace {

cv::Rect to_cv(const dlib::rectangle& r) {
  return {static_cast<int>(r.left()), static_cast<int>(r.top()), static_cast<int>(r.width()), static_cast<int>(r.height())};
}

dlib::rectangle to_dlib(const cv::Rect& r) { return {r.x, r.y, r.x + r.width - 1, r.y + r.height - 1}; }

Eigen::MatrixX2d to_eigen(const dlib::full_object_detection& d) {
  Eigen::MatrixX2d m(static_cast<Eigen::Index>(d.num_parts()), 2);
  for (unsigned long i = 0; i < d.num_parts(); ++i) m.row(static_cast<Eigen::Index>(i)) << d.part(i).x(), d.part(i).y();
  return m;
}

}  // namespace

struct DlibDetector::Impl {
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
};

DlibDetector::DlibDetector() : impl_(std::make_unique<Impl>()) {}
DlibDetector::~DlibDetector() = default;
DlibDetector::DlibDetector(DlibDetector&&) noexcept = default;
DlibDetector& DlibDetector::operator=(DlibDetector&&) noexcept = default;

std::vector<cv::Rect> DlibDetector::detect(const cv::Mat& image) {
  std::vector<dlib::rect_detection> found;
  if (image.type() == CV_8UC3) {
    impl_->detector(dlib::cv_image<dlib::bgr_pixel>(image), found, 0.0);
  } else if (image.type() == CV_8UC1) {
    impl_->detector(dlib::cv_image<unsigned char>(image), found, 0.0);
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.detection_confidence > b.detection_confidence; });
  std::vector<cv::Rect> out;
  for (const auto& d : found) out.push_back(to_cv(d.rect));
  return out;
}

struct DlibShapePredictor::Impl {
  dlib::shape_predictor sp;
};

struct DlibTraining {
  static DlibShapePredictor wrap(dlib::shape_predictor sp) {
    auto impl = std::make_shared<DlibShapePredictor::Impl>();
    impl->sp = std::move(sp);
    DlibShapePredictor p;
    p.impl_ = std::move(impl);
    return p;
  }
};

Result<DlibShapePredictor> DlibShapePredictor::load(const std::filesystem::path& path) {
  dlib::shape_predictor sp;
  try {
    dlib::deserialize(path.string()) >> sp;
  } catch (const std::exception& e) {
    return Error(ErrorKind::kIo, path.string(), "", std::string("not a readable dlib shape_predictor: ") + e.what());
  }
  return DlibTraining::wrap(std::move(sp));
}

int DlibShapePredictor::num_parts() const { return static_cast<int>(impl_->sp.num_parts()); }

Eigen::MatrixX2d DlibShapePredictor::predict(const cv::Mat& image, const cv::Rect& box) const {
  if (image.type() == CV_8UC3) return to_eigen(impl_->sp(dlib::cv_image<dlib::bgr_pixel>(image), to_dlib(box)));
  return to_eigen(impl_->sp(dlib::cv_image<unsigned char>(image), to_dlib(box)));
}

Result<DlibShapePredictor> train_dlib_shape_predictor(const std::vector<DlibTrainSample>& samples, const DlibTrainOptions& options) {
  const std::string src = "train_dlib_shape_predictor";
  if (samples.empty()) return Error(ErrorKind::kInvalid, src, "samples", "no sample");
  std::vector<dlib::cv_image<unsigned char>> images;
  std::vector<std::vector<dlib::full_object_detection>> objects;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const DlibTrainSample& s = samples[i];
    const std::string field = "samples[" + std::to_string(i) + "]";
    if (s.gray.type() != CV_8UC1) return Error(ErrorKind::kInvalid, src, field + ".gray", "expected an 8-bit gray image");
    if (s.points.rows() != samples[0].points.rows() || s.points.rows() == 0) {
      return Error(ErrorKind::kInvalid, src, field + ".points",
                   "expected " + std::to_string(samples[0].points.rows()) + " points, found " + std::to_string(s.points.rows()));
    }
    std::vector<dlib::point> parts;
    for (Eigen::Index p = 0; p < s.points.rows(); ++p) {
      parts.emplace_back(std::lround(s.points(p, 0)), std::lround(s.points(p, 1)));
    }
    images.emplace_back(s.gray);
    objects.push_back({dlib::full_object_detection(to_dlib(s.box), parts)});
  }
  dlib::shape_predictor_trainer trainer;
  trainer.set_num_threads(static_cast<unsigned long>(std::max(0, options.threads)));
  try {
    return DlibTraining::wrap(trainer.train(images, objects));
  } catch (const std::exception& e) {
    return Error(ErrorKind::kInvalid, src, "", std::string("dlib refused the samples: ") + e.what());
  }
}

}  // namespace avateer::bench
