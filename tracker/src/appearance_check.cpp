// AppearanceCheck (appearance_check.h).
#include "appearance_check.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "avateer/blendshapes/reconstruct_face.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::tracker::detail {

Result<AppearanceCheck> AppearanceCheck::create(const face::FaceTemplate& t) {
  if (t.manifest.ibug68.size() != 68) return Error(ErrorKind::kInvalid, "appearance check", "template.ibug68", "no 68-point map");
  // The frontal template shape in a patch-sized image fills half of it; scale it up to 80%.
  auto frontal = face::frontal_template_shape(t, kPatchSide, kPatchSide);
  if (!frontal) return frontal.error();
  AppearanceCheck c;
  c.canonical_.resize(68, 2);
  for (int k = 0; k < 68; ++k) c.canonical_.row(k) = frontal->row(t.manifest.ibug68[static_cast<std::size_t>(k)]);
  const Eigen::RowVector2d centre = c.canonical_.colwise().mean();
  const Eigen::RowVector2d size = c.canonical_.colwise().maxCoeff() - c.canonical_.colwise().minCoeff();
  const double s = 0.8 * kPatchSide / std::max(size.x(), size.y());
  for (int k = 0; k < 68; ++k) {
    c.canonical_.row(k) = (c.canonical_.row(k) - centre) * s + Eigen::RowVector2d(0.5 * (kPatchSide - 1), 0.5 * (kPatchSide - 1));
  }
  return c;
}

Appearance AppearanceCheck::measure(const cv::Mat& bgr, const Eigen::MatrixX2d& points68) {
  Appearance a;
  auto sim = numerics::fit_similarity_2d(points68, canonical_);
  if (!sim) {
    a.contrast = 0;
    a.similarity = -1;
    return a;
  }
  // Warp the colour frame into the small patch first, then make it grey (a whole frame's
  // conversion would cost more than the rest of the test).
  const cv::Matx23d m(sim->a, -sim->b, sim->t.x(), sim->b, sim->a, sim->t.y());
  cv::warpAffine(bgr, colour_, m, cv::Size(kPatchSide, kPatchSide), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  cv::cvtColor(colour_, grey_, cv::COLOR_BGR2GRAY);
  grey_.convertTo(patch_, CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(patch_, mean, stddev);
  a.contrast = stddev[0];
  if (has_reference_) {
    cv::Mat r;
    cv::matchTemplate(patch_, reference_, r, cv::TM_CCOEFF_NORMED);
    a.similarity = std::isfinite(r.at<float>(0, 0)) ? r.at<float>(0, 0) : -1.0;
  }
  return a;
}

void AppearanceCheck::accept(bool restart) {
  if (patch_.empty()) return;
  if (restart || !has_reference_) {
    patch_.copyTo(reference_);
    has_reference_ = true;
  } else {
    cv::addWeighted(reference_, 1.0 - kReferenceRate, patch_, kReferenceRate, 0.0, reference_);
  }
}

}  // namespace avateer::tracker::detail
