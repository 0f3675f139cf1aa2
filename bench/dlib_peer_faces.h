// bench/dlib_peer_faces.h — the photos of a dataset (faces68, faces68-large, any DATA that
// avateer-eval reads) as the dlib peer sees them: images, ground truth, the cross-validation
// group, and the face box dlib's own detector gives (no dlib types here).
//
// The detection protocol, the same for every landmarker we compare on faces68:
//   1. dlib's HOG detector on the image as it is;
//   2. if that finds no face matching the ground truth, the same on a 2x copy (bilinear), boxes
//      halved back into the image's pixels;
//   a detection matches when its IoU with the bounding box of the 68 ground-truth points is at
//   least kMinMatchIou, and the best-matching one is taken (photos may show several people).
//   A face with no match is a miss, which the evaluation counts as a failure.
//
// Mirrors (for training only): the image flipped left-right, x -> (width - 1) - x in 0-based
// pixels, and the points re-ordered through the iBUG 68 mirror table (asm_core::ibug68_mirror, trainer::flip_shape), so that
// point i of the mirrored face is again the iBUG point i (e.g. 36, the outer corner of the eye on
// the image's left, comes from the original's 45).
//
// Thread safety: plain data and free functions. Nothing here prints.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/trainer/training_data.h"
#include "dlib_peer.h"

namespace avateer::bench {

inline constexpr double kMinMatchIou = 0.25;

struct Face {
  std::string name;             // relative image path, e.g. "helen/18489332_4.jpg" (trainer::LabelledFace::name)
  std::string group;            // trainer::fold_group_of(name) (the folds' own groups: dlib_peer_folds.h)
  cv::Mat bgr;                  // the photo
  cv::Mat gray;                 // the same, cv::COLOR_BGR2GRAY
  Eigen::MatrixX2d truth;       // 68 x 2, 0-based pixels
  std::optional<cv::Rect> box;  // dlib's detection, or none (a miss)
  bool box_from_2x = false;     // found only on the 2x copy
};

// The faces of `inputs` as avateer-eval loads them without a template (trainer::load_labelled_data:
// folders of .pts / 68-point .avateer.json, dlib XML, manifests), each image read with OpenCV.
// Bad input (a malformed .pts, an unreadable image, a face without 68 points) is left out and
// listed in `problems`; `labelled` are the same faces as the trainer sees them (for the folds).
// Fails as load_labelled_data does (no usable face in an input, ...).
struct LoadedFaces {
  std::vector<Face> faces;
  std::vector<trainer::LabelledFace> labelled;  // faces[i] is labelled[i]
  std::vector<Error> problems;
};
Result<LoadedFaces> load_faces(const std::vector<std::filesystem::path>& inputs);

// The detection protocol of the header comment; sets face.box and face.box_from_2x.
void detect_face(DlibDetector& detector, Face& face);

// Intersection over union of two boxes (0 when either is empty).
double iou(const cv::Rect& a, const cv::Rect& b);

// The bounding box of points (P x 2), rounded outwards to whole pixels.
cv::Rect bounding_box(const Eigen::MatrixX2d& points);

// The mirror image of points in an image `width` pixels wide (header comment).
Eigen::MatrixX2d mirror_points(const Eigen::MatrixX2d& points68, int width);
cv::Rect mirror_box(const cv::Rect& box, int width);

// Where dlib's detector puts its box relative to the bounding box B of the ground-truth points,
// averaged over faces it found: its centre at B's centre + (dx * B.width, dy * B.height), its size
// (sw * B.width, sh * B.height). Used to give the training faces that the detector missed a box
// of the detector's kind, so that every training face is used.
struct BoxFromPoints {
  double dx = 0, dy = 0, sw = 1, sh = 1;
  int faces = 0;  // how many detections it averages (0: the identity)
  cv::Rect apply(const Eigen::MatrixX2d& points) const;
};
BoxFromPoints calibrate_boxes(const std::vector<Face>& faces, const std::vector<int>& items);

}  // namespace avateer::bench
