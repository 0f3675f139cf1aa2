// The dlib sparse source of auto_fit.h: the only annotator file that includes dlib.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/serialize.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "avateer/annotator/auto_fit.h"

namespace avateer::annotator {
namespace {

class DlibSource final : public SparseSource {
 public:
  explicit DlibSource(dlib::shape_predictor sp) : sp_(std::move(sp)) {}

  Result<std::vector<Eigen::MatrixX2d>> find_faces(const cv::Mat& bgr) override {
    if (bgr.type() != CV_8UC3) return Error(ErrorKind::kInvalid, "dlib sparse source", "image", "expected 8-bit BGR");
    // dlib finds faces from about 80 px wide: look again on a 2x copy when nothing is found.
    double scale = 1.0;
    std::vector<dlib::rect_detection> found;
    detector_(dlib::cv_image<dlib::bgr_pixel>(bgr), found, 0.0);
    cv::Mat big;
    if (found.empty() && std::max(bgr.cols, bgr.rows) <= 2048) {
      cv::resize(bgr, big, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
      detector_(dlib::cv_image<dlib::bgr_pixel>(big), found, 0.0);
      scale = 0.5;
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.rect.area() > b.rect.area(); });
    std::vector<Eigen::MatrixX2d> out;
    for (const auto& d : found) {
      const dlib::full_object_detection shape =
          scale == 1.0 ? sp_(dlib::cv_image<dlib::bgr_pixel>(bgr), d.rect) : sp_(dlib::cv_image<dlib::bgr_pixel>(big), d.rect);
      if (shape.num_parts() != 68) continue;
      Eigen::MatrixX2d m(68, 2);
      // cv::resize by 2 puts pixel centre x2 of the copy at (x2 + 0.5) / 2 - 0.5 of the original.
      const double offset = scale == 1.0 ? 0.0 : -0.25;
      for (unsigned long i = 0; i < 68; ++i) {
        m.row(static_cast<Eigen::Index>(i)) << shape.part(i).x() * scale + offset, shape.part(i).y() * scale + offset;
      }
      out.push_back(std::move(m));
    }
    return out;
  }
  std::string name() const override { return "dlib 68-point predictor"; }

 private:
  dlib::frontal_face_detector detector_ = dlib::get_frontal_face_detector();
  dlib::shape_predictor sp_;
};

}  // namespace

Result<std::unique_ptr<SparseSource>> dlib_sparse_source(const std::filesystem::path& predictor) {
  dlib::shape_predictor sp;
  try {
    dlib::deserialize(predictor.string()) >> sp;
  } catch (const std::exception& e) {
    return Error(ErrorKind::kIo, predictor.string(), "predictor", std::string("cannot load dlib's shape predictor: ") + e.what());
  }
  if (sp.num_parts() != 68) return Error(ErrorKind::kInvalid, predictor.string(), "num_parts", "expected a 68-point predictor");
  return std::unique_ptr<SparseSource>(new DlibSource(std::move(sp)));
}

}  // namespace avateer::annotator
