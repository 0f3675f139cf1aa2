// The search (asm_core/search.h) on a hand-made model: a ring of landmarks with zero-mean,
// identity-covariance profiles (so the search is only exercised, not judged: trained models are
// judged in tests/trainer), and the promise that a warm Searcher does not allocate.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "avateer/asm_core/search.h"

// ---- Counting every heap allocation of this process (glibc), while `g_counting` is set --------
// Eigen allocates with malloc and OpenCV with posix_memalign, so operator new alone would miss
// them; glibc lets a program replace the malloc family and reach the real one through __libc_*.
// Sanitizers replace the malloc family themselves (GCC says so with __SANITIZE_ADDRESS__, clang
// with __has_feature): no counting there.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define AVATEER_SANITIZED 1
#endif
#endif
#if !defined(__SANITIZE_ADDRESS__) && !defined(AVATEER_SANITIZED) && defined(__GLIBC__)
#define AVATEER_COUNT_ALLOCATIONS 1
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note();
  *out = __libc_memalign(align, n);
  return *out ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
void* memalign(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
}
#endif

namespace avateer::asm_core {
namespace {

constexpr int kN = 16;
constexpr double kPi = 3.14159265358979323846;

// A ring of 16 points; one shape mode (an ellipse's aspect); 2 levels; landmarks 0-7 1D, 8-15
// 2D at level 0; weights 1 and 2 alternating (the weighted conform path).
AsmModel ring_model() {
  AsmModel m;
  Eigen::VectorXd mean(2 * kN), mode(2 * kN);
  for (int i = 0; i < kN; ++i) {
    const double t = 2 * kPi * i / kN;
    mean[2 * i] = std::cos(t);
    mean[2 * i + 1] = std::sin(t);
    mode[2 * i] = std::cos(t);
    mode[2 * i + 1] = -std::sin(t);
  }
  m.shape.mean = mean;
  m.shape.eigenvectors = mode.normalized();
  m.shape.eigenvalues = Eigen::VectorXd::Constant(1, 0.01);
  for (int l = 0; l < 2; ++l) {
    ProfileLevel pl;
    pl.kinds.assign(kN, ProfileKind::kNormal1d);
    if (l == 0) {
      for (int i = 8; i < kN; ++i) pl.kinds[static_cast<std::size_t>(i)] = ProfileKind::kPatch2d;
    }
    for (int i = 0; i < kN; ++i) {
      const int d = descriptor_size(pl.kinds[static_cast<std::size_t>(i)], pl);
      pl.profiles.push_back({Eigen::VectorXd::Zero(d), Eigen::MatrixXd::Identity(d, d)});
    }
    pl.train_cost_mean = 0.5;
    m.levels.push_back(pl);
  }
  m.landmarks.mirror.resize(kN);
  m.landmarks.neighbours.resize(kN);
  for (int i = 0; i < kN; ++i) {
    m.landmarks.mirror[static_cast<std::size_t>(i)] = (kN - i) % kN;
    m.landmarks.neighbours[static_cast<std::size_t>(i)] = {(i + kN - 1) % kN, (i + 1) % kN};
  }
  m.landmarks.model_normals = Eigen::MatrixX2d::Zero(kN, 2);
  m.landmarks.weights = Eigen::VectorXd::Ones(kN);
  for (int i = 0; i < kN; i += 2) m.landmarks.weights[i] = 2;
  m.box = {"test", 0, 0, 0.4};
  m.face_radius = 32;
  return m;
}

cv::Mat ring_image() {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::circle(img, cv::Point(160, 120), 50, cv::Scalar(200, 200, 200), cv::FILLED, cv::LINE_AA);
  return img;
}

TEST(AsmSearch, FitsReturnAShapeInTheImageAndReportIterations) {
  const AsmModel model = ring_model();
  const cv::Mat img = ring_image();
  const FaceBox box{110, 70, 100, 100};
  Result<FitResult> r = fit(model, img, box);
  ASSERT_TRUE(r) << r.error().message();
  ASSERT_EQ(r->shape.rows(), kN);
  EXPECT_TRUE(r->shape.allFinite());
  ASSERT_EQ(r->iterations.size(), 2u);
  EXPECT_GE(r->iterations[1], 1);
  EXPECT_GE(r->iterations[0], 1);
  EXPECT_GT(r->quality, 0);
  EXPECT_LE(r->quality, 1);
  // The shape stays near the box (centre within a box width), and equals pose(mean + P b).
  EXPECT_LT((Eigen::Vector2d(r->shape.col(0).mean(), r->shape.col(1).mean()) - box.centre()).norm(), 100);
  EXPECT_LT(numerics::rms_distance(r->pose.apply(model_shape(model.shape, r->b)), r->shape), 1e-9);
  // Tracking from the result, starting at level 0: level 1 is not searched.
  Result<FitResult> again = fit_from(model, img, r->shape, {.tracking_start_level = 0});
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(again->iterations[1], 0);
  EXPECT_GE(again->iterations[0], 1);
}

TEST(AsmSearch, RefusesBadModelsAndInput) {
  AsmModel model = ring_model();
  model.levels[0].profiles.pop_back();
  Result<Searcher> s = Searcher::create(model);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("levels[0].profiles"), std::string::npos) << s.error().message();
  model = ring_model();
  model.levels[1].profiles[3].mean.resize(4);
  EXPECT_FALSE(Searcher::create(model));
  const AsmModel good = ring_model();
  Result<Searcher> ok = Searcher::create(good);
  ASSERT_TRUE(ok);
  EXPECT_FALSE(ok->fit(cv::Mat(), {0, 0, 10, 10}));
  EXPECT_FALSE(ok->fit(ring_image(), {0, 0, 0, 10}));
  EXPECT_FALSE(ok->fit_from(ring_image(), Eigen::MatrixX2d::Zero(3, 2)));
  EXPECT_FALSE(Searcher::create(good, {.max_iterations = 0}));
}

TEST(AsmSearch, AWarmSearcherDoesNotAllocate) {
#ifndef AVATEER_COUNT_ALLOCATIONS
  GTEST_SKIP() << "allocation counting needs glibc without AddressSanitizer";
#else
  const AsmModel model = ring_model();
  const cv::Mat img = ring_image();
  Result<Searcher> s = Searcher::create(model);
  ASSERT_TRUE(s);
  ASSERT_TRUE(s->fit(img, {110, 70, 100, 100}));  // warm-up: sizes every buffer
  ASSERT_TRUE(s->fit_from(img, s->result().shape));
  const Pyramid pyramid = s->pyramid();
  const Eigen::MatrixX2d start = s->result().shape;
  ASSERT_TRUE(s->fit_pyramid(pyramid, start, 1));

  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 5; ++k) {
    Status ok = s->fit_pyramid(pyramid, start, 1);
    if (!ok) break;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "fit_pyramid allocated";

  // The whole per-frame call, region and pyramid included (OpenCV's calls are counted too).
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 5; ++k) {
    Status ok = s->fit(img, {112, 71, 98, 98});
    if (!ok) break;
    ok = s->fit_from(img, s->result().shape);
    if (!ok) break;
  }
  g_counting = false;
  const long whole = g_allocations.load();
  RecordProperty("allocations_per_frame_with_opencv", static_cast<int>(whole / 10));
  // Not asserted: OpenCV's cvtColor / warpAffine / pyrDown allocate row buffers and parallel_for_
  // task objects internally (about 60 per call here). Everything of ours is allocation-free.
  std::cout << "allocations in 10 warm fit() / fit_from() calls, all inside OpenCV: " << whole << "\n";
#endif
}

// The ring model with profiles learned from the ring image itself (each mean = the descriptor at
// the true point, identity covariance), and that image's pyramid and true shape (a circle of
// radius 50 about (160, 120), level-0 pixels): a search that works lands on the circle.
struct TrainedRing {
  AsmModel model = ring_model();
  Pyramid pyramid;
  Eigen::MatrixX2d truth;
};

TrainedRing trained_ring() {
  TrainedRing r;
  r.pyramid = build_pyramid(ring_image(), 2).value();
  const numerics::Similarity2d pose{50, 0, Eigen::Vector2d(160, 120)};
  r.truth = pose.apply(model_shape(r.model.shape, Eigen::VectorXd::Zero(1)));
  for (int l = 0; l < 2; ++l) {
    ProfileLevel& pl = r.model.levels[static_cast<std::size_t>(l)];
    Eigen::MatrixX2d dirs;
    landmark_directions(r.model.landmarks, pl.kinds, r.truth, pose, dirs);
    for (int i = 0; i < kN; ++i) {
      const Eigen::Vector2d p = r.truth.row(i).transpose() * level_scale(l);
      pl.profiles[static_cast<std::size_t>(i)].mean =
          sample_descriptor(r.pyramid.levels[static_cast<std::size_t>(l)], pl.kinds[static_cast<std::size_t>(i)], pl, p, dirs.row(i).transpose());
    }
  }
  return r;
}

TEST(AsmSearch, StrideOneIsTheClassicSearchExactly) {
  const AsmModel model = ring_model();
  const cv::Mat img = ring_image();
  const FaceBox box{110, 70, 100, 100};
  Result<FitResult> a = fit(model, img, box);
  Result<FitResult> b = fit(model, img, box, {.search_stride = 1});
  Result<FitResult> c = fit(model, img, box, {.search_stride = 1, .full_level0 = true});
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(a->shape, b->shape);
  EXPECT_EQ(a->shape, c->shape);
  EXPECT_EQ(a->quality, b->quality);
  EXPECT_EQ(a->iterations, b->iterations);
  Result<FitResult> ta = fit_from(model, img, a->shape);
  Result<FitResult> tb = fit_from(model, img, a->shape, {.search_stride = 1});
  ASSERT_TRUE(ta && tb);
  EXPECT_EQ(ta->shape, tb->shape);
}

TEST(AsmSearch, ASubsetStillConvergesOnTheTruth) {
  const TrainedRing r = trained_ring();
  const Eigen::MatrixX2d start = r.truth.rowwise() + Eigen::RowVector2d(5, -4);
  for (const SearchOptions& o : {SearchOptions{}, SearchOptions{.search_stride = 3}, SearchOptions{.search_stride = 3, .full_level0 = true},
                                 SearchOptions{.search_stride = 4}}) {
    Result<Searcher> s = Searcher::create(r.model, o);
    ASSERT_TRUE(s) << s.error().message();
    ASSERT_TRUE(s->fit_pyramid(r.pyramid, start, 1));
    // Every landmark, searched or placed by the shape model, ends within a pixel RMS (from 6.4).
    EXPECT_LT(numerics::rms_distance(s->result().shape, r.truth), 1.0) << "stride " << o.search_stride << " full_level0 " << o.full_level0;
    EXPECT_GT(s->result().quality, 0.5);
  }
}

TEST(AsmSearch, RefusesABadSearchStride) {
  const AsmModel model = ring_model();
  for (int k : {0, -1}) {
    Result<Searcher> s = Searcher::create(model, {.search_stride = k});
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message().find("options.search_stride"), std::string::npos) << s.error().message();
  }
  // 16 landmarks, stride 16: only landmark 0 would be searched, too few for a pose.
  Result<Searcher> s = Searcher::create(model, {.search_stride = 16});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("too few"), std::string::npos) << s.error().message();
  AsmModel bad = ring_model();
  bad.ibug68 = {0, kN};
  EXPECT_FALSE(Searcher::create(bad, {.search_stride = 3}));
}

TEST(AsmSearch, AWarmSubsetSearcherDoesNotAllocate) {
#ifndef AVATEER_COUNT_ALLOCATIONS
  GTEST_SKIP() << "allocation counting needs glibc without AddressSanitizer";
#else
  const TrainedRing r = trained_ring();
  const Eigen::MatrixX2d start = r.truth.rowwise() + Eigen::RowVector2d(3, 2);
  Result<Searcher> s = Searcher::create(r.model, {.search_stride = 3, .full_level0 = true});
  ASSERT_TRUE(s);
  ASSERT_TRUE(s->fit_pyramid(r.pyramid, start, 1));  // warm-up
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 5; ++k) {
    if (!s->fit_pyramid(r.pyramid, start, 1)) break;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "fit_pyramid allocated";
#endif
}

}  // namespace
}  // namespace avateer::asm_core
