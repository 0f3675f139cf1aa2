// The 21 real photos of ../shared/data/faces68 with their ground truth, and the profile search's
// settings measured on them: shared by the overfit test (run under ASan too) and the 7-fold
// cross-validation (release build only: dlib's detector and seven trainings under ASan take
// longer than the suite's per-test limit).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "avateer/asm_core/search.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/train.h"

namespace avateer::trainer::faces68 {

namespace fs = std::filesystem;

struct Face {
  std::string relative;  // e.g. "helen/18489332_4.jpg"
  TrainingSample sample;
};

inline std::vector<Face> load_faces68(const fs::path& root) {
  std::vector<fs::path> images;
  for (const char* folder : {"300vw", "helen", "lfpw"}) {
    for (const auto& e : fs::directory_iterator(root / folder)) {
      const std::string ext = e.path().extension().string();
      if ((ext == ".jpg" || ext == ".png") && fs::exists(fs::path(e.path()).replace_extension(".pts"))) images.push_back(e.path());
    }
  }
  std::sort(images.begin(), images.end());
  std::vector<Face> faces;
  for (const fs::path& p : images) {
    Face f;
    f.relative = fs::relative(p, root).generic_string();
    f.sample.image = cv::imread(p.string(), cv::IMREAD_COLOR);
    auto pts = schema::read_pts(fs::path(p).replace_extension(".pts"));
    EXPECT_TRUE(pts) << pts.error().message();
    EXPECT_FALSE(f.sample.image.empty()) << p;
    if (!pts || f.sample.image.empty()) continue;
    f.sample.shape = *pts;
    faces.push_back(std::move(f));
  }
  return faces;
}

// Mean point-to-point error over the inter-ocular distance (outer eye corners 36, 45).
inline double nme(const Eigen::MatrixX2d& shape, const Eigen::MatrixX2d& truth) {
  const double iod = (truth.row(36) - truth.row(45)).norm();
  return (shape - truth).rowwise().norm().mean() / iod;
}

// Options tuned on these folds (see the report in the CV test's output).
// The settings measured best on these folds (the test prints what they give). Tried, with mean
// NME over the 21 photos (the start, the mean placed in the detector's box, is 13.7%):
//   4 levels 15.3%, 5 levels 29.9%, 2 levels 12.9%, 3 levels 12.1% (face radius 64 px: level 3
//   is a 16 px face, too small to search); then with 3 levels: clamp 3 sigma 12.1%, 2.5 11.5%,
//   2 11.2%, 1.5 11.1%; profile shrinkage toward the diagonal auto (D / (n + D)) 11.1%, 0.5
//   10.7%, 0.8 11.0%, 1 (diagonal) 12.1%; ridge 0.1 11.0%; half length 3 12.4%, 5 (range 5)
//   11.8%; search range 3 12.8%, 6 11.1%; face radius 48 18.1%, 96 11.3%; 2D descriptors for
//   the 51 interior points at level 0 11.4% / levels 0-1 11.6%; 15 iterations 17.2%; variance
//   share 0.95 11.7%. Differences under about 0.5% are within the noise of 21 photos.
// These figures are the classic profile search's (SearchKind::kProfiles); the regression cascade,
// now the default, is tested in train_cascade_data_test.cpp.
inline TrainOptions faces68_options() {
  TrainOptions o;
  o.search = SearchKind::kProfiles;
  o.levels = 3;
  o.clamp_sigmas = 1.5;
  o.shrinkage = 0.5;
  return o;
}

inline asm_core::SearchOptions faces68_search() { return {}; }

}  // namespace avateer::trainer::faces68
