// avateer/tracker/landmark_source.h — where a frame's face landmarks come from: detection, a fit
// from a face box, and tracking from the previous frame's shape.
//
// Three sources, and one way to open any of them from a spec string (open_landmark_source):
// - asm_landmark_source(model): a trained avateer model (avateer-train; asm_core/landmarker.h),
//   the primary path. Its own detector finds the face (the one its box placement was learned for:
//   dlib's HOG detector for models trained now, the Haar cascade for older ones; Landmarker::create
//   picks it from the model's BoxPlacement::detector); the search fits the model from the box
//   or, when tracking, from the previous shape. A dense model of the template (avateer-train
//   --template) gives one landmark per template vertex (SourceFit::dense, N x 2), and its 68
//   correspondence points (points68). Quality: the search's own score (asm_core/search.h).
// - dlib_landmark_source(): the embedded default, for a fresh clone with no trained model: dlib's
//   HOG frontal face detector, run by asm-core (asm_core::FaceDetector with its default options:
//   on a 2x copy of a frame whose shorter side is under 800 px, else on the frame and on a 2x copy
//   only when that finds nothing; asm_core/detect.h), and
//   its 68-point predictor from libdlib-data (/usr/share/dlib/shape_predictor_68_face_landmarks.dat,
//   trained on 300-W). Tracking runs the predictor in the box that the last detection had relative
//   to its shape, moved onto the previous shape. dlib gives neither dense points nor a quality:
//   `dense` is empty and `quality` NaN (the tracker densifies through the template, sparse_to_dense.h,
//   and scores the fit there).
//
// - pts_landmark_source(dir): ground truth, for measuring what comes after the landmarks: the
//   iBUG .pts (68 points) beside each image of a folder (photo.jpg and photo.pts). A frame is
//   found again by its pixels (size and a hash of its 8-bit BGR data, decoded as the image-folder
//   frame source decodes it), so any order of frames, repeated frames and re-detections work; a
//   frame that is none of the folder's images has no face. Quality 1, no dense points.
//
//   auto src = open_landmark_source("default");             // or "dlib", "pts:faces/", "face.avtm"
//   auto boxes = (*src)->detect(frame);                     // largest first
//   Result<SourceFit> f = (*src)->fit(frame, (*boxes)[0]);
//   Result<SourceFit> g = (*src)->track(next_frame, *f);   // from the previous shape
//
// Conventions: image pixels, x right, y down, 0-based pixel centres; points68 in 300-W order.
// Images are 8-bit BGR.
// Failure: the factories fail (kIo) naming the model or predictor file when it cannot be read,
// (kInvalid) when a model has no 68-point map. detect/fit/track fail (kInvalid) on an image that
// is not 8-bit BGR. No face is not a failure: an empty list.
// Thread safety: a source is one thread's. Nothing is printed.
// Tests: tests/tracker/landmark_source_data_test.cpp.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/asm_core/detect.h"
#include "avateer/asm_core/search.h"
#include "avateer/data_schema/result.h"

namespace avateer::tracker {

inline constexpr std::string_view kDlibPredictorPath = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

using asm_core::FaceBox;

// One face's landmarks in one frame.
struct SourceFit {
  FaceBox box;                // the box it was fitted in (detected, or derived from the previous shape)
  Eigen::MatrixX2d points68;  // 68 x 2
  Eigen::MatrixX2d dense;     // N x 2, one per landmark of a dense model; empty for a sparse source
  double quality = 0;         // 0..1 from the source's own score; NaN when the source has none
};

class LandmarkSource {
 public:
  virtual ~LandmarkSource() = default;

  virtual Result<std::vector<FaceBox>> detect(const cv::Mat& bgr) = 0;
  virtual Result<SourceFit> fit(const cv::Mat& bgr, const FaceBox& box) = 0;
  virtual Result<SourceFit> track(const cv::Mat& bgr, const SourceFit& previous) = 0;

  // "dlib 68-point predictor", "avateer model face.avtm (1386 landmarks)".
  virtual std::string name() const = 0;
  // N of SourceFit::dense (0: a sparse source, 68 points only).
  virtual int dense_count() const = 0;

  // detect, then fit every box: the 68 points of each face, largest first.
  Result<std::vector<Eigen::MatrixX2d>> find_faces(const cv::Mat& bgr);
};

// A landmark source named by a string, as the programs' --model option takes it:
//   "" or "default"   the trained model at default_face_model_path() (model_path.h) when that file
//                     exists, else the embedded default (dlib); `chosen_because` says which, and why
//   "dlib"            the embedded default; "dlib:PREDICTOR" dlib with another predictor file
//   "pts:DIR"         pts_landmark_source(DIR)
//   "model:FILE"      asm_landmark_source(FILE, search); any other string is a model FILE too
struct LandmarkSpec {
  enum class Kind { kDlib, kPts, kModel };
  Kind kind = Kind::kDlib;
  std::filesystem::path path;  // the predictor, folder or model
  std::string chosen_because;  // for a default, a sentence: "using the trained model P (...)" or
                               // "no trained model at P: using the embedded default ..."; else empty
};
// Fails (kInvalid, source "landmark source spec", field "spec") when a prefix names no file.
Result<LandmarkSpec> parse_landmark_spec(std::string_view spec);
// The source's factory (and its failures). `search` applies to a model.
Result<std::unique_ptr<LandmarkSource>> open_landmark_source(const LandmarkSpec& spec, const asm_core::SearchOptions& search = {});
// parse_landmark_spec, then the above.
Result<std::unique_ptr<LandmarkSource>> open_landmark_source(std::string_view spec, const asm_core::SearchOptions& search = {});

// The embedded default. Fails (kIo) naming the predictor file when it cannot be loaded.
Result<std::unique_ptr<LandmarkSource>> dlib_landmark_source(const std::filesystem::path& predictor = std::filesystem::path(kDlibPredictorPath));
// The search a live tracker runs with an avateer model (avateer-track's default): every 4th
// landmark (plus the 68 correspondence points) searched, the shape model placing the rest, and at
// most 3 iterations per level. On 600 frames of franck.mp4 a dense model's tracking fit took
// 0.89x dlib's predict time in the same run (the library's full search: 3.9x), with less jitter
// (1.23% vs 1.38% of the IOD raw) and as close to dlib's points (7.3% vs 7.5%): a dense level
// never met the convergence test, so iterations past the first few only added noise.
asm_core::SearchOptions live_search_options();

// A trained avateer model. Fails as read_model / Landmarker::create do; (kInvalid) when the model
// has no 68-point map. `search` configures its Searcher (asm_core/search.h; e.g. search_stride).
Result<std::unique_ptr<LandmarkSource>> asm_landmark_source(const std::filesystem::path& model, const asm_core::SearchOptions& search = {});

// Ground truth from the .pts beside the images of `folder`. Fails (kIo) when the folder cannot be
// read or an image cannot be, (kInvalid) when no image has a .pts or a .pts does not hold 68
// points, and as read_pts does (naming the file and line) for a malformed .pts.
Result<std::unique_ptr<LandmarkSource>> pts_landmark_source(const std::filesystem::path& folder);

}  // namespace avateer::tracker
