// bench/dlib_peer_folds.h — the non-benchmark mode of bench_dlib_peer: dlib's trainer in k-fold
// cross-validation on faces68 (trainer::cross_validate), and dlib's 300-W model on every face.
//
// Protocol (the README's "Peers to measure against"):
// - folds: trainer::assign_folds over trainer::fold_group_of groups, k folds, the given seed;
// - training set of a fold: every face outside it plus its mirror (dlib_peer_faces.h), each with
//   dlib's detector box, or for a face the detector missed a box of the detector's kind placed
//   from its points (calibrate_boxes over the fold's found training faces); gray images;
// - dlib::shape_predictor_trainer with default settings;
// - test: each face of the fold with its detector box; a miss counts as a failure;
// - reference: the 300-W model on all faces with the same boxes (it was trained on 300-W, which
//   holds the HELEN and LFPW photos: not a held-out figure).
// Prints a line per fold and the summaries; with an output folder, also writes
// dlib_trained_cv.json, dlib_300w.json and ced.png there.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "dlib_peer_faces.h"

namespace avateer::bench {

struct FoldsRun {
  int folds = 7;
  std::uint64_t seed = 1;
  int threads = 0;                        // dlib trainer threads (0: dlib's default, one)
  std::filesystem::path predictor_300w;   // the 300-W model file
  std::filesystem::path out;              // empty: print only
};

// Returns the process exit code (0 on success); prints progress and results to stdout, errors to stderr.
int run_folds(const std::vector<Face>& faces, const FoldsRun& run);

}  // namespace avateer::bench
