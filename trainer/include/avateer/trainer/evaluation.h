// avateer/trainer/evaluation.h — how good a 68-point landmarker is: NME, failure rates, the CED
// curve and its area, per-region errors, and the k-fold cross-validation loop that produces them.
//
// The measures (the 300-W conventions; every percentage is a plain number, 9.82 means 9.82 %):
// - NME of one face: the mean over the 68 points of the Euclidean distance between the shape and
//   the ground truth, divided by the inter-ocular distance |truth[36] - truth[45]| (0-based iBUG
//   points: the outer eye corners), times 100.
//       nme = 100 / 68 * sum_i |shape_i - truth_i| / |truth_36 - truth_45|
//   The region NMEs (jaw 0-16, brows 17-26, nose 27-35, eyes 36-47, mouth 48-67) are the same mean
//   over that region's points only, with the same denominator.
// - A set of n faces, of which the detector `found` some; a face not found (a miss) has no NME.
//   mean_nme, median_nme and the region means are over the found faces only (the median of an
//   even count is the mean of the two middle values); they are NaN when nothing was found.
//   fail8 and fail10 are over ALL n faces, a miss counting as a failure:
//       fail8 = 100 * #{misses, and found faces with nme > 8} / n         (strictly greater)
// - CED (cumulative error distribution) over all n faces, misses never counted as below:
//       CED(e) = #{found faces with nme <= e} / n,   e in percent
//   and its area up to 8 %, normalised by the width 8 so a perfect landmarker scores 100:
//       auc8 = 100 * (1 / 8) * integral_0^8 CED(e) de = 100 / n * sum_found max(0, 8 - nme) / 8
//   computed exactly (the step function integrated in closed form, not sampled on a grid).
//
//   std::vector<FaceOutcome> faces;                                   // one per test face
//   faces.push_back(face_error(shape, truth).value());                // found
//   faces.push_back(std::nullopt);                                    // missed by the detector
//   EvaluationSummary s = summarize(faces);
//   std::cout << s.report() << "\n";  write_summary_json("eval.json", s);
//   write_ced_png("ced.png", {ced_curve("ours", faces), ced_curve("dlib", dlib_faces)});
//
// Cross-validation (cross_validate) runs the same loop for any landmarker: for each fold f it calls
// the caller's `train(train_items, f)`, which returns a Predictor for that fold, and then the
// Predictor on each test item of fold f. Items are indices into the caller's own data (images,
// boxes, annotations), so this header knows nothing of images, detectors or any library's types:
// a dlib predictor (bench/dlib_peer.cpp) and our ASM plug into the same loop. Augmentation such as
// flips belongs inside `train`, on its training items only.
//
// Failure: face_error refuses (kInvalid, field named) shapes that are not 68 x 2, non-finite
// values and a ground truth whose eye corners coincide. Callback errors are passed through with
// the fold and item added. Plot files fail with kIo naming the file.
// Thread safety: pure functions; cross_validate calls its callbacks one at a time, in fold order,
// on the calling thread. Nothing is printed.
// Tests: tests/trainer/evaluation_test.cpp (unit); bench/dlib_peer_folds.cpp uses it on faces68.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "avateer/data_schema/result.h"

namespace avateer::trainer {

inline constexpr int kIbug68Points = 68;
// The inter-ocular distance of NME: the outer eye corners (0-based iBUG indices).
inline constexpr int kOuterEyeCornerA = 36;
inline constexpr int kOuterEyeCornerB = 45;
// The failure thresholds and the AUC limit of the summary, percent of inter-ocular distance.
inline constexpr double kFailThresholdA = 8.0;
inline constexpr double kFailThresholdB = 10.0;
inline constexpr double kAucLimit = 8.0;

// A region of the 68 points: points first .. last, inclusive (0-based).
struct LandmarkRegion {
  std::string_view name;
  int first = 0;
  int last = 0;
};
inline constexpr int kIbug68RegionCount = 5;
inline constexpr std::array<LandmarkRegion, kIbug68RegionCount> kIbug68Regions = {
    {{"jaw", 0, 16}, {"brows", 17, 26}, {"nose", 27, 35}, {"eyes", 36, 47}, {"mouth", 48, 67}}};

// The error of one face that was found.
struct FaceError {
  double nme = 0;                                       // percent of inter-ocular distance
  std::array<double, kIbug68RegionCount> region_nme{};  // the same per kIbug68Regions entry
  bool operator==(const FaceError&) const = default;
};

// One test face: its error, or std::nullopt when the detector missed it.
using FaceOutcome = std::optional<FaceError>;

// The error of `shape` against `truth`, both 68 x 2 in the same pixel frame (0-based, any
// origin). Fails (kInvalid) on another size, a non-finite value, or |truth_36 - truth_45| < 1e-9.
Result<FaceError> face_error(const Eigen::MatrixX2d& shape, const Eigen::MatrixX2d& truth);

// What a set of faces scores (see the header comment for every definition).
struct EvaluationSummary {
  int n = 0;                                         // faces in the set
  int found = 0;                                     // faces the detector found (that have an NME)
  double mean_nme = 0;                               // percent, over found faces; NaN when found == 0
  double median_nme = 0;                             // percent, over found faces; NaN when found == 0
  double fail8 = 0;                                  // percent of n: misses plus nme > 8 (0 when n == 0)
  double fail10 = 0;                                 // percent of n: misses plus nme > 10
  double auc8 = 0;                                   // percent: area under CED(e) for e in [0, 8], over 8
  std::array<double, kIbug68RegionCount> regions{};  // mean region NME over found faces; NaN when none

  // One line, e.g. "n 21, found 18, NME mean 3.21 median 2.95, fail8 14.29 fail10 14.29,
  // AUC8 52.40 (%); jaw 4.10 brows 3.60 nose 2.90 eyes 2.20 mouth 2.80".
  std::string report() const;
};

EvaluationSummary summarize(const std::vector<FaceOutcome>& faces);

// The summary as a JSON object with keys n, found, mean_nme, median_nme, fail8, fail10, auc8 and
// groups (an object: jaw, brows, nose, eyes, mouth -> mean region NME); NaN is written as null.
std::string format_summary_json(const EvaluationSummary& s);
// Writes format_summary_json(s) atomically. Fails (kIo) naming the file.
Status write_summary_json(const std::filesystem::path& path, const EvaluationSummary& s);

// One named curve of a CED plot: each face's NME (percent), std::nullopt for a miss.
struct CedCurve {
  std::string name;                        // shown in the legend (ASCII: cv::putText's font)
  std::vector<std::optional<double>> nme;  // one per face; CED(e) = #{nme <= e} / nme.size()
};

CedCurve ced_curve(std::string name, const std::vector<FaceOutcome>& faces);

// CED(e) of `curve` (0 for an empty curve).
double ced_at(const CedCurve& curve, double nme_percent);

struct CedPlotOptions {
  int width = 640;        // pixels, 240 .. 8192
  int height = 480;       // pixels, 180 .. 8192
  double max_nme = 10.0;  // x axis from 0 to this, percent, > 0
  std::string title = "CED";
};

// Draws the curves (at most kCedMaxCurves, each at least one face) as staircases on white, x = NME
// 0 .. max_nme percent with a tick per percent, y = proportion of faces 0 .. 1 with a tick per
// 0.1, one colour per curve in a fixed order (blue, red, green, orange, purple, ...) and a legend
// in the corner of the axes that hides the least of the curves. Returns a width x height CV_8UC3
// (BGR) image. Fails (kInvalid) on bad options, no curves, too many, or an empty or non-finite
// curve.
inline constexpr int kCedMaxCurves = 8;
Result<cv::Mat> draw_ced(const std::vector<CedCurve>& curves, const CedPlotOptions& options = {});

// draw_ced, written as a PNG through a temporary file in the same folder renamed over `path`.
// Fails (kIo) naming the file when it cannot be written; `path` is then left as it was.
Status write_ced_png(const std::filesystem::path& path, const std::vector<CedCurve>& curves, const CedPlotOptions& options = {});

// ---- Cross-validation ------------------------------------------------------------------------

// A trained landmarker applied to one item: its 68 x 2 shape in the item's ground-truth frame,
// std::nullopt when its detector found no face, or an error (unreadable image, ...) that stops
// the evaluation.
using Predictor = std::function<Result<std::optional<Eigen::MatrixX2d>>(int item)>;

// Trains on `train_items` (indices into the caller's data) for fold `fold` and returns the fold's
// Predictor, which may own the trained model (capture it by value or shared_ptr).
using TrainFold = std::function<Result<Predictor>(const std::vector<int>& train_items, int fold)>;

// Called after each fold with its index, the fold count and the fold's own summary.
using FoldDone = std::function<void(int fold, int folds, const EvaluationSummary& fold_summary)>;

struct CrossValidation {
  std::vector<int> folds;                               // n: the fold of each item (as given)
  std::vector<std::optional<Eigen::MatrixX2d>> shapes;  // n: each item's prediction when its fold was held out
  std::vector<FaceOutcome> faces;                       // n: each item's error
  std::vector<EvaluationSummary> fold_summaries;        // k
  EvaluationSummary summary;                            // over all n items
};

// k-fold cross-validation (see the header comment). `truth` holds each item's 68 x 2 ground truth
// and `folds` its fold (assign_folds in folds.h); k = max(folds) + 1. Every item is predicted
// exactly once, by the model trained without its fold.
// Fails (kInvalid) when truth and folds differ in size or are empty, a fold index is negative, a
// fold in 0 .. k-1 has no item, or k < 2; passes on an error of `train` or a Predictor (the field
// names the fold and item), or of face_error on a prediction.
Result<CrossValidation> cross_validate(const std::vector<Eigen::MatrixX2d>& truth, const std::vector<int>& folds, const TrainFold& train,
                                       const FoldDone& fold_done = {});

// One landmarker on the given items (a model trained elsewhere, e.g. a reference): each item's
// prediction and error, in the order of `items`. Fails (kInvalid) on an item outside truth or an
// empty Predictor, and passes on a Predictor's or face_error's error (field "item[i]...").
struct ItemsEvaluation {
  std::vector<std::optional<Eigen::MatrixX2d>> shapes;
  std::vector<FaceOutcome> faces;
  EvaluationSummary summary;
};
Result<ItemsEvaluation> evaluate_items(const std::vector<Eigen::MatrixX2d>& truth, const std::vector<int>& items, const Predictor& predict);

}  // namespace avateer::trainer
