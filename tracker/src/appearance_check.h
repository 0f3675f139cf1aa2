// The tracker's appearance test (face_tracker.h, step 3): does the image at the tracked shape
// still look like the face that was detected?
//
// The face is resampled into a small canonical patch (kPatchSide^2 grey pixels): the 2D
// similarity that maps its 68 points onto the template's frontal 68 points (reconstruct_face.h's
// frontal template shape, scaled into the patch) warps the grey image. Two numbers come out:
// - contrast: the patch's standard deviation in grey levels (a wall, or a face covered by a flat
//   hand, has almost none);
// - similarity: the normalised cross-correlation (-1..1) of the patch with a reference, the patch
//   at the detection, blended toward later patches (reference <- (1 - r) reference + r patch,
//   r = kReferenceRate, each accepted frame) so that slow changes of expression and light follow.
// Private to the tracker (tracker/src).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::tracker::detail {

inline constexpr int kPatchSide = 40;
inline constexpr double kReferenceRate = 0.05;

struct Appearance {
  double contrast = 0;    // grey levels
  double similarity = 1;  // NCC with the reference; 1 when there is no reference yet
};

class AppearanceCheck {
 public:
  // Fails (kInvalid) when the template has no 68-point map or a flat neutral.
  static Result<AppearanceCheck> create(const face::FaceTemplate& t);
  // The patch of `bgr` at `points68` (68 x 2 pixels), and how it compares with the reference.
  Appearance measure(const cv::Mat& bgr, const Eigen::MatrixX2d& points68);
  // Makes the last measured patch the reference (restart: true) or blends it in.
  void accept(bool restart);
  void reset() { has_reference_ = false; }

 private:
  Eigen::MatrixX2d canonical_;                 // 68 x 2, patch pixels
  cv::Mat colour_, grey_, patch_, reference_;  // 8-bit patches, then CV_32F
  bool has_reference_ = false;
};

}  // namespace avateer::tracker::detail
