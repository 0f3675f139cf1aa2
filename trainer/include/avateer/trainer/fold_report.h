// avateer/trainer/fold_report.h — one evaluation run's per-face results as a JSON file, written
// alike by avateer-eval (--faces-json) and bench_dlib_peer (--out), so that two landmarkers run on
// the same data and the same folds (folds.h, assign_dataset_folds) can be compared face by face,
// and their CED curves drawn again from the files.
//
// The file (format "avateer.eval_faces", version 1):
//   {"format": "avateer.eval_faces", "version": 1,
//    "landmarker": "dlib trainer, 5-fold CV",      // what was run (free text)
//    "folds": 5, "seed": 1,                         // folds 0 and seed null: a model evaluated as is
//    "crops_csv": ["../shared/data/faces68-large/crops.csv"],   // the grouping's source photos
//    "summary": {...},                              // format_summary_json (evaluation.h)
//    "fold_summaries": [{...}, ...],                // one per fold (empty without folds)
//    "faces": [{"image": "afw/111076519_1.jpg", "group": "afw/111076519", "fold": 0,
//               "found": true, "nme": 3.21}, ...]}   // nme in percent; null when not found
// `image` is the face's name in the assignment (FoldPlan::name: "<folder>/<file>" by its
// crops.csv, else its path relative to its input): the key to match two files' faces by.
//
//   RunReport r{"avateer ASM, 5-fold", 5, 1, plan.crops_csv, cv.summary, cv.fold_summaries, {}};
//   for (...) r.faces.push_back({plan.name[i], plan.group[i], plan.fold[i], cv.faces[i]});
//   write_run_json("faces.json", r);
//
// Read back with read_run_json (avateer-eval --plot draws the CED curves of several files in one
// figure); the fuzzer tests/trainer/fuzz_eval_faces.cpp runs its parser on untrusted bytes.
// Thread safety: pure functions. Nothing is printed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/trainer/evaluation.h"

namespace avateer::trainer {

struct FaceRecord {
  std::string image;    // the face's name (header comment)
  std::string group;    // its cross-validation group
  int fold = -1;        // its fold; -1: no folds (written as null)
  FaceOutcome outcome;  // its error, or none when the detector missed it
  int face = 0;         // the face's index within its annotation file (written when > 0)
};

struct RunReport {
  std::string landmarker;
  int folds = 0;  // 0: a model evaluated as it is
  std::uint64_t seed = 0;
  std::vector<std::filesystem::path> crops_csv;
  EvaluationSummary summary;
  std::vector<EvaluationSummary> fold_summaries;
  std::vector<FaceRecord> faces;
};

std::string format_run_json(const RunReport& r);
// Writes format_run_json(r) atomically. Fails (kIo) naming the file.
Status write_run_json(const std::filesystem::path& path, const RunReport& r);

// The largest file read_run_json reads, and the most faces it accepts.
inline constexpr std::size_t kMaxRunJsonBytes = std::size_t{256} << 20;
inline constexpr std::size_t kMaxRunJsonFaces = 10'000'000;

// Reads a file written by write_run_json back: landmarker, folds, seed, crops_csv and every face
// (image, group, fold, face, and its outcome: found with nme, or a miss; only the NME is kept, the
// region errors read back as NaN). The summaries are not read: summarize(outcomes) gives them
// again. Fails (kParse) on text that is not JSON, (kVersion) on another format or version, and
// (kInvalid) on a field of the wrong type or out of range (a negative or non-finite NME, found
// without an NME), naming the source and the field (e.g. "faces[12].nme"); never aborts.
Result<RunReport> parse_run_json(std::string_view text, const std::string& source);
Result<RunReport> read_run_json(const std::filesystem::path& path);

}  // namespace avateer::trainer
