// bench_face_solvers: the per-frame solvers a renderer and the tracker run after the landmarks, on
// the default template (1,386 vertices), timed here rather than in the test suite (their behaviour
// is tested in tests/blendshapes/expression_weights_test.cpp and tests/tracker/head_pose_test.cpp).
//
//   bench_face_solvers [benchmark flags]
//     expression_weights/cold   solve_expression_weights from zero weights (AU12_L 0.6, AU26 0.4 at
//                               20 degrees of yaw and 10 of pitch, 0.5 px of noise)
//     expression_weights/warm   the next frame (AU12_L 0.62, AU26 0.38), started at this one's weights
//     expression_basis          make_expression_basis of the template
//     head_pose/epnp            estimate_head_pose: EPnP + Levenberg-Marquardt
//     head_pose/sqpnp           SQPnP + Levenberg-Marquardt
//     head_pose/last_pose       Levenberg-Marquardt from the previous frame's pose
// The numbers are synthetic projections of the template (a pinhole camera, 640 x 480), seeded:
// each case solves the same problem every iteration. CPU time on a shared machine: compare cases
// of one run.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/expression_weights.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/tracker/head_pose.h"

namespace {

using namespace avateer;

struct Scene {
  face::FaceTemplate tmpl = face::generate_default_template();
  face::ExpressionBasis basis = face::make_expression_basis(tmpl).value();
  tracker::PoseTarget target = tracker::pose_target(tmpl).value();
  schema::Camera camera = tracker::default_camera(640, 480);
  schema::Pose pose;
  Eigen::MatrixX2d expression_now, expression_next, neutral;

  Scene() {
    pose.rotation = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX());
    pose.translation = {0.01, -0.015, -0.6};
    expression_now = noisy({{"AU12_L", 0.6}, {"AU26", 0.4}}, 7);
    expression_next = noisy({{"AU12_L", 0.62}, {"AU26", 0.38}}, 8);
    neutral = noisy({}, 9);
  }
  Eigen::MatrixX2d noisy(const face::Weights& w, unsigned seed) const {
    Eigen::MatrixX2d l = face::project(face::evaluate_shape(tmpl, w).value(), pose, camera).pixels;
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0, 0.5);
    for (Eigen::Index i = 0; i < l.rows(); ++i) l.row(i) += Eigen::RowVector2d(n(rng), n(rng));
    return l;
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void BM_ExpressionCold(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(face::solve_expression_weights(s.basis, s.expression_now, s.pose, s.camera).value().rms_px);
}
BENCHMARK(BM_ExpressionCold)->Name("expression_weights/cold")->Unit(benchmark::kMillisecond);

void BM_ExpressionWarm(benchmark::State& state) {
  const Scene& s = scene();
  face::ExpressionOptions warm;
  warm.initial = face::solve_expression_weights(s.basis, s.expression_now, s.pose, s.camera).value().values;
  for (auto _ : state) benchmark::DoNotOptimize(face::solve_expression_weights(s.basis, s.expression_next, s.pose, s.camera, warm).value().rms_px);
}
BENCHMARK(BM_ExpressionWarm)->Name("expression_weights/warm")->Unit(benchmark::kMillisecond);

void BM_ExpressionBasis(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(face::make_expression_basis(s.tmpl).value().shape_count());
}
BENCHMARK(BM_ExpressionBasis)->Name("expression_basis")->Unit(benchmark::kMillisecond);

void head_pose(benchmark::State& state, const tracker::HeadPoseOptions& o) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(tracker::estimate_head_pose(s.target, s.neutral, s.camera, o).value().rms_px);
}

void BM_HeadPoseEpnp(benchmark::State& state) { head_pose(state, {}); }
BENCHMARK(BM_HeadPoseEpnp)->Name("head_pose/epnp")->Unit(benchmark::kMillisecond);

void BM_HeadPoseSqpnp(benchmark::State& state) {
  tracker::HeadPoseOptions o;
  o.start = tracker::PnpStart::kSqpnp;
  head_pose(state, o);
}
BENCHMARK(BM_HeadPoseSqpnp)->Name("head_pose/sqpnp")->Unit(benchmark::kMillisecond);

void BM_HeadPoseLast(benchmark::State& state) {
  tracker::HeadPoseOptions o;
  o.initial_pose = tracker::estimate_head_pose(scene().target, scene().neutral, scene().camera).value().pose;
  head_pose(state, o);
}
BENCHMARK(BM_HeadPoseLast)->Name("head_pose/last_pose")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
