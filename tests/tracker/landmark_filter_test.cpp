// The landmark filters and the jitter meter (unit).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avateer/numerics/similarity_2d.h"
#include "avateer/tracker/face_tracker.h"
#include "avateer/tracker/landmark_filter.h"
#include "avateer/tracker/track_metrics.h"

namespace avateer::tracker {
namespace {

constexpr std::int64_t kFrameNs = 40'000'000;  // 25 fps

TEST(OneEuro, TimeThatDoesNotAdvanceKeepsTheOutput) {
  LandmarkFilter f;
  Eigen::MatrixX2d p = Eigen::MatrixX2d::Constant(3, 2, 10.0);
  f.filter(p, 0, 50);
  const Eigen::MatrixX2d once = f.filter(p.array() + 5.0, kFrameNs, 50);
  EXPECT_EQ(f.filter(p.array() + 100.0, kFrameNs, 50), once);  // a repeated frame changes nothing
  EXPECT_EQ(f.filter(p.array() + 100.0, kFrameNs / 2, 50), once);
}

// A still face with 0.5 px noise: the filter removes most of the jitter; a face moving at constant
// speed: beta > 0 lags it less than beta = 0 does.
TEST(OneEuro, StillNoiseIsRemovedAndBetaCutsTheLagOfMotion) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  Eigen::MatrixX2d base(68, 2);
  for (int i = 0; i < 68; ++i) base.row(i) << 100 + 2 * i, 120 + (i % 7) * 5;
  base.row(36) << 100, 100;
  base.row(45) << 180, 100;  // IOD 80 px
  LandmarkFilter still({.min_cutoff_hz = 1.0, .beta = 4.0});
  JitterMeter raw_j, filtered_j;
  for (int t = 0; t < 300; ++t) {
    Eigen::MatrixX2d p = base;
    for (Eigen::Index k = 0; k < p.size(); ++k) p.data()[k] += noise(rng);
    raw_j.add(p);
    filtered_j.add(still.filter(p, t * kFrameNs, 80));
  }
  EXPECT_LT(filtered_j.jitter_percent(), 0.4 * raw_j.jitter_percent());

  auto lag_after = [&](double beta) {
    LandmarkFilter f({.min_cutoff_hz = 1.0, .beta = beta});
    Eigen::MatrixX2d out;
    for (int t = 0; t < 50; ++t) out = f.filter(base.array() + 4.0 * t, t * kFrameNs, 80);  // 100 px/s
    return std::abs((base.array() + 4.0 * 49).matrix()(0, 0) - out(0, 0));
  };
  EXPECT_LT(lag_after(4.0), 0.5 * lag_after(0.0));
}

// The head's similarity and the face's own motion filtered apart: the first sample passes, a face
// held still (even turned and scaled) is reproduced, noise is removed, and a face that only moves
// rigidly keeps its shape exactly while it is followed.
TEST(StabilisedFilter, PassesHoldsDenoisesAndKeepsTheShapeUnderRigidMotion) {
  Eigen::MatrixX2d base(68, 2);
  for (int i = 0; i < 68; ++i) base.row(i) << 100 + 3 * std::cos(i * 0.37) * (10 + i % 5), 120 + 40 * std::sin(i * 0.61);
  base.row(36) << 80, 100;
  base.row(45) << 160, 100;
  StabilisedLandmarkFilter f({.min_cutoff_hz = 2.0, .beta = 1.0}, {.min_cutoff_hz = 0.5, .beta = 1.0});
  EXPECT_TRUE(f.filter(base, 0, 80).isApprox(base, 1e-12));
  Eigen::MatrixX2d out;
  for (int t = 1; t < 200; ++t) out = f.filter(base, t * kFrameNs, 80);
  EXPECT_LT((out - base).cwiseAbs().maxCoeff(), 1e-9);

  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  StabilisedLandmarkFilter g({.min_cutoff_hz = 2.0, .beta = 1.0}, {.min_cutoff_hz = 0.5, .beta = 1.0});
  JitterMeter raw_j, filtered_j;
  for (int t = 0; t < 300; ++t) {
    Eigen::MatrixX2d p = base;
    for (Eigen::Index k = 0; k < p.size(); ++k) p.data()[k] += noise(rng);
    raw_j.add(p);
    filtered_j.add(g.filter(p, t * kFrameNs, 80));
  }
  EXPECT_LT(filtered_j.jitter_percent(), 0.4 * raw_j.jitter_percent());

  // Rigid motion only: turning 10 degrees per second while drifting right.
  StabilisedLandmarkFilter h({.min_cutoff_hz = 2.0, .beta = 1.0}, {.min_cutoff_hz = 0.5, .beta = 1.0});
  const Eigen::RowVector2d c = base.colwise().mean();
  for (int t = 0; t < 50; ++t) {
    const double angle = 10.0 * M_PI / 180 * t * 0.04;
    Eigen::Matrix2d r;
    r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    const Eigen::MatrixX2d p = (((base.rowwise() - c) * r.transpose()).rowwise() + c).rowwise() + Eigen::RowVector2d(2.0 * t, 0);
    out = h.filter(p, t * kFrameNs, 80);
    // The output is a similarity of the input shape (no distortion), whatever its lag.
    auto back = numerics::fit_similarity_2d(base, out);
    ASSERT_TRUE(back);
    EXPECT_LT((back->apply(base) - out).cwiseAbs().maxCoeff(), 1e-6) << t;
  }
}

TEST(Jitter, ConstantVelocityHasNoneAndNoiseHasItsShare) {
  Eigen::MatrixX2d base = Eigen::MatrixX2d::Zero(68, 2);
  base.row(45) << 100, 0;  // IOD 100
  JitterMeter j;
  for (int t = 0; t < 10; ++t) j.add(base.array() + 3.0 * t);
  EXPECT_NEAR(j.jitter_percent(), 0.0, 1e-9);
  EXPECT_EQ(j.triples(), 8);
  // One point displaced by 1 px in x at one frame: d = 1, -2, 1 at three triples.
  JitterMeter k;
  for (int t = 0; t < 5; ++t) {
    Eigen::MatrixX2d p = base;
    if (t == 2) p(10, 0) += 1.0;
    k.add(p);
  }
  EXPECT_NEAR(k.jitter_percent(), 100.0 * std::sqrt((1.0 + 4.0 + 1.0) / (100.0 * 100.0) / (3 * 68)), 1e-9);
  // A frame without a face breaks the triples around it.
  JitterMeter gap;
  gap.add(base);
  gap.add({});
  gap.add(base);
  EXPECT_TRUE(std::isnan(gap.jitter_percent()));
}

TEST(Jitter, TimeSummary) {
  const TimeSummary s = summarize_times({5, 1, 3, 2, 4});
  EXPECT_DOUBLE_EQ(s.mean_ms, 3);
  EXPECT_DOUBLE_EQ(s.p99_ms, 5);
  EXPECT_EQ(s.count, 5u);
  EXPECT_EQ(summarize_times({}).count, 0u);
}

}  // namespace
}  // namespace avateer::tracker
