// The cross-validation loop and the evaluation of one landmarker over items (evaluation.h).
#include <algorithm>
#include <string>

#include "avateer/trainer/evaluation.h"
#include "avateer/trainer/folds.h"

namespace avateer::trainer {

namespace {

Error in_item(const Error& e, const std::string& where) {
  return Error(e.kind(), e.source(), e.field().empty() ? where : where + "." + e.field(), e.what());
}

// Predicts and scores items[j] for every j, appending to shapes and faces.
Status predict_items(const std::vector<Eigen::MatrixX2d>& truth, const std::vector<int>& items, const Predictor& predict, const std::string& where,
                     std::vector<std::optional<Eigen::MatrixX2d>>& shapes, std::vector<FaceOutcome>& faces) {
  for (int item : items) {
    const std::string at = where + "item[" + std::to_string(item) + "]";
    Result<std::optional<Eigen::MatrixX2d>> shape = predict(item);
    if (!shape) return in_item(shape.error(), at);
    if (!shape->has_value()) {
      shapes.emplace_back(std::nullopt);
      faces.emplace_back(std::nullopt);
      continue;
    }
    Result<FaceError> e = face_error(**shape, truth[static_cast<std::size_t>(item)]);
    if (!e) return in_item(e.error(), at);
    shapes.emplace_back(std::move(*shape));
    faces.emplace_back(*e);
  }
  return Ok{};
}

}  // namespace

Result<CrossValidation> cross_validate(const std::vector<Eigen::MatrixX2d>& truth, const std::vector<int>& folds, const TrainFold& train,
                                       const FoldDone& fold_done) {
  const std::string src = "cross_validate";
  if (truth.empty()) return Error(ErrorKind::kInvalid, src, "truth", "no item");
  if (truth.size() != folds.size()) {
    return Error(ErrorKind::kInvalid, src, "folds",
                 "expected one fold per item (" + std::to_string(truth.size()) + "), found " + std::to_string(folds.size()));
  }
  if (!train) return Error(ErrorKind::kInvalid, src, "train", "no training callback");
  const int lowest = *std::min_element(folds.begin(), folds.end());
  if (lowest < 0) return Error(ErrorKind::kInvalid, src, "folds", "a fold index is negative (" + std::to_string(lowest) + ")");
  const int k = *std::max_element(folds.begin(), folds.end()) + 1;
  if (k < 2) return Error(ErrorKind::kInvalid, src, "folds", "expected at least 2 folds, found " + std::to_string(k));

  CrossValidation cv;
  cv.folds = folds;
  cv.shapes.resize(truth.size());
  cv.faces.resize(truth.size());
  for (int f = 0; f < k; ++f) {
    const std::string at = "fold[" + std::to_string(f) + "]";
    const std::vector<int> test = items_in_fold(folds, f);
    if (test.empty())
      return Error(ErrorKind::kInvalid, src, "folds", "fold " + std::to_string(f) + " of 0 .. " + std::to_string(k - 1) + " has no item");
    Result<Predictor> predictor = train(items_not_in_fold(folds, f), f);
    if (!predictor) return in_item(predictor.error(), at);
    if (!*predictor) return Error(ErrorKind::kInvalid, src, at, "the training callback returned an empty Predictor");
    std::vector<std::optional<Eigen::MatrixX2d>> shapes;
    std::vector<FaceOutcome> faces;
    if (Status s = predict_items(truth, test, *predictor, at + ".", shapes, faces); !s) return s.error();
    for (std::size_t j = 0; j < test.size(); ++j) {
      cv.shapes[static_cast<std::size_t>(test[j])] = std::move(shapes[j]);
      cv.faces[static_cast<std::size_t>(test[j])] = faces[j];
    }
    cv.fold_summaries.push_back(summarize(faces));
    if (fold_done) fold_done(f, k, cv.fold_summaries.back());
  }
  cv.summary = summarize(cv.faces);
  return cv;
}

Result<ItemsEvaluation> evaluate_items(const std::vector<Eigen::MatrixX2d>& truth, const std::vector<int>& items, const Predictor& predict) {
  if (!predict) return Error(ErrorKind::kInvalid, "evaluate_items", "predict", "no Predictor");
  for (int item : items) {
    if (item < 0 || item >= static_cast<int>(truth.size())) {
      return Error(ErrorKind::kInvalid, "evaluate_items", "items",
                   "item " + std::to_string(item) + " outside 0 .. " + std::to_string(static_cast<int>(truth.size()) - 1));
    }
  }
  ItemsEvaluation out;
  if (Status s = predict_items(truth, items, predict, "", out.shapes, out.faces); !s) return s.error();
  out.summary = summarize(out.faces);
  return out;
}

}  // namespace avateer::trainer
