// avateer/annotator/auto_fit.h — the annotator's auto-fit: detect each face, find its 68 sparse
// landmarks, and fit the template to them (blendshapes/fit_annotation.h), so that the template
// lands on the face and the user only refines.
//
// Sparse sources:
// - pts: the photo's own 68 ground-truth points, the iBUG `<stem>.pts` beside it (one face). The
//   fit is face::densify_68 (blendshapes/densify.h), the very function the trainer densifies
//   68-point ground truth with (trainer/training_data.h), so a photo annotated here and the same
//   .pts densified for training give the same landmarks.
// - dlib (the default): dlib's HOG frontal face detector (asm_core/detect.h: on a 2x copy when the
//   shorter image side is under 800 px, else on the image and on a 2x copy only when that finds
//   nothing) and its 68-point predictor from libdlib-data
//   (/usr/share/dlib/shape_predictor_68_face_landmarks.dat). It was trained on 300-W, which
//   includes the HELEN and LFPW photos of ../shared/data/faces68: score it elsewhere.
// - a trained avateer model (avateer-train; asm_core/landmarker.h): the detector its box placement
//   was learned for (dlib's HOG detector by default, a Haar cascade for older models), and its
//   68 correspondence points.
// Images are read with OpenCV (Debian's dlib::load_image decodes these files wrongly).
//
//   auto src = tracker::open_landmark_source("dlib");  // or "face.avtm"
//   Result<AutoFitResult> r = auto_fit_image("p.jpg", tmpl, **src);
//   // or, from the photo's own .pts: auto_fit_image_points("p.jpg", tmpl, {read_pts68("p.pts").value()})
//   write_annotation(annotation_path_for_image("p.jpg"), r->annotation);   // one faces[] entry per face
//
// Thread safety: a SparseSource is one thread's. Nothing is printed.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/result.h"
#include "avateer/tracker/landmark_source.h"

namespace avateer::annotator {

// The sparse sources are the tracker's (tracker/landmark_source.h): dlib's 68-point predictor, or
// a trained avateer model's 68 correspondence points.
using SparseSource = tracker::LandmarkSource;
using tracker::kDlibPredictorPath;

// Open one with tracker::open_landmark_source("dlib" or a model file, tracker/landmark_source.h).

struct AutoFitFace {
  Eigen::MatrixX2d sparse;  // the source's 68 points
  double fit_rms_px = 0;    // the template fit's RMS at those points before its landing
};

struct AutoFitResult {
  schema::Annotation annotation;   // image: file name (the annotation sits beside it), size, SHA-256
  std::vector<AutoFitFace> faces;  // as annotation.faces, what each came from
};

// Auto-fits every face of `image` (none found: an annotation with no faces), each face's 68
// points through face::densify_68. Fails (kIo) naming the image when it cannot be read or
// decoded, or with the source's or the fit's error (field "faces[k]....").
Result<AutoFitResult> auto_fit_image(const std::filesystem::path& image, const face::FaceTemplate& t, SparseSource& source);

// The same with the faces' 68 points given (68 x 2 each, 0-based pixels of the image), e.g. its
// .pts: the "pts" source. Fails as auto_fit_image.
Result<AutoFitResult> auto_fit_image_points(const std::filesystem::path& image, const face::FaceTemplate& t,
                                            const std::vector<Eigen::MatrixX2d>& faces68);

// "<stem>.pts" beside the image.
std::filesystem::path pts_path_for_image(const std::filesystem::path& image);
// The 68 points of a .pts file. Fails (kIo, kParse) as schema::read_pts does, and (kInvalid, field
// "n_points") naming the file when it holds another number of points.
Result<Eigen::MatrixX2d> read_pts68(const std::filesystem::path& pts);

}  // namespace avateer::annotator
