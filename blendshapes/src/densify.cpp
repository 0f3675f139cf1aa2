// densify_68 (densify.h).
#include "avateer/blendshapes/densify.h"

#include <string>

#include "avateer/blendshapes/fit_sparse.h"

namespace avateer::face {
namespace {

std::string prefixed(const std::string& prefix, const std::string& field) { return field.empty() ? prefix : prefix + ": " + field; }

}  // namespace

Result<FittedAnnotation> densify_68(const FaceTemplate& t, const Eigen::MatrixX2d& points68, int width, int height) {
  auto pts = ibug68_points(t, points68);
  if (!pts) return Error(pts.error().kind(), pts.error().source(), prefixed("points68", pts.error().field()), pts.error().what());
  auto fitted = fit_annotation(t, *pts, width, height);
  if (!fitted) return Error(fitted.error().kind(), fitted.error().source(), prefixed("fit", fitted.error().field()), fitted.error().what());
  return fitted;
}

}  // namespace avateer::face
