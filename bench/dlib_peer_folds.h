// bench/dlib_peer_folds.h — the non-benchmark mode of bench_dlib_peer: dlib's trainer in k-fold
// cross-validation (trainer::cross_validate) on any data avateer-eval reads (faces68 by default,
// faces68-large, ...), and dlib's 300-W model on every face.
//
// Protocol (the README's "Peers to measure against"):
// - folds: trainer::assign_face_folds, the one assignment of the data that avateer-eval uses too
//   (folds.h: crops of one source photo by the dataset's crops.csv, else whole file-name groups),
//   k folds (5 by default, as avateer-eval's), the given seed: the same faces in the same folds;
// - training set of a fold: every face outside it plus its mirror (dlib_peer_faces.h), each with
//   dlib's detector box, or for a face the detector missed a box of the detector's kind placed
//   from its points (calibrate_boxes over the fold's found training faces); gray images;
// - dlib::shape_predictor_trainer with default settings;
// - test: each face of the fold with its detector box; a miss counts as a failure;
// - reference: the 300-W model on all faces with the same boxes (it was trained on 300-W, which
//   holds the HELEN, LFPW and AFW photos: not a held-out figure).
// Prints a line per fold and the summaries (and a line per face for up to kMaxFaceLines faces);
// with an output folder, also writes there dlib_trained_cv.json and dlib_300w.json (summaries),
// dlib_trained_cv_faces.json and dlib_300w_faces.json (every face's fold, found and NME, with the
// per-fold summaries: trainer/fold_report.h, the format of avateer-eval --faces-json) and ced.png.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dlib_peer_faces.h"

namespace avateer::bench {

inline constexpr std::size_t kMaxFaceLines = 100;

struct FoldsRun {
  int folds = 5;
  std::string data_label = "faces68";  // the data's name in titles
  std::uint64_t seed = 1;
  int threads = 0;                       // dlib trainer threads (0: dlib's default, one)
  std::filesystem::path predictor_300w;  // the 300-W model file
  std::filesystem::path out;             // empty: print only
};

// Returns the process exit code (0 on success); prints progress and results to stdout, errors to stderr.
int run_folds(LoadedFaces& data, const FoldsRun& run);

// --test: dlib's trainer on ALL of `train` (faces + mirrors, dlib's boxes, boxes placed from the
// points for faces it missed), scored on `test` with dlib's boxes beside the 300-W model; printed,
// and with run.out written as dlib_trained_test.json (+ _faces.json) and ced_test.png.
int run_train_test(LoadedFaces& train, LoadedFaces& test, const FoldsRun& run);

}  // namespace avateer::bench
