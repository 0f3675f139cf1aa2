// Offscreen previews of a face template (avateer-template preview, tests, README images): the
// posed, shaped template drawn with the Lambert program, the camera framing the face.
#pragma once

#include <opencv2/core/mat.hpp>

#include "avateer/blendshapes/face_template.h"

namespace avateer::apps {

struct PreviewOptions {
  int width = 512, height = 512;
  // The face's rotation in degrees, right-handed about template axes: yaw about +Y (positive turns
  // the face toward its own left, the viewer's right), pitch about +X (positive brings the top of
  // the head toward the viewer: the face looks down), roll about +Z (positive tilts the head
  // toward the face's own right shoulder... counter-clockwise as the viewer sees it).
  // R = R_yaw * R_pitch * R_roll.
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  face::Weights weights;
  bool wireframe = false;  // draw the triangle edges over the shading
};

// Renders with an EGL surfaceless device (Mesa llvmpipe works). Returns a BGR image, row 0 at the
// top. Fails when no GL context can be made, or the weights name unknown shapes.
Result<cv::Mat> render_preview(const face::FaceTemplate& t, const PreviewOptions& options);

}  // namespace avateer::apps
