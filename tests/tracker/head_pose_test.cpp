// Head pose by solvePnP (tracker/head_pose.h): the OpenCV-axes conversion equals cv::projectPoints
// and round-trips; the default template projected at a known pose gives that pose back (exactly,
// and within a degree under 1 px noise), from scratch, from a guess and from a bad guess; units
// become metres; bad inputs are refused naming the field. The per-frame call is timed in
// bench/face_solvers_bench.cpp, not here.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/expression_weights.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/tracker/head_pose.h"
// OpenCV's Eigen bridge needs Eigen first.
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace avateer::tracker {
namespace {

const face::FaceTemplate& tmpl() {
  static const face::FaceTemplate t = face::generate_default_template();
  return t;
}

const PoseTarget& neutral_target() {
  static const PoseTarget p = pose_target(tmpl()).value();
  return p;
}

const schema::Camera& camera() {
  static const schema::Camera c = default_camera(640, 480);
  return c;
}

double deg(double d) { return d * M_PI / 180; }

// 20 degrees of yaw, 10 of pitch, translated off-centre, 0.6 m in front of the camera.
schema::Pose known_pose() {
  schema::Pose p;
  p.rotation = Eigen::AngleAxisd(deg(20), Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(deg(10), Eigen::Vector3d::UnitX());
  p.translation = {0.03, -0.02, -0.6};
  return p;
}

Eigen::MatrixX2d landmarks_at(const schema::Pose& pose, const Eigen::MatrixX3d& shape) { return face::project(shape, pose, camera()).pixels; }

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.normalized().angularDistance(b.normalized()); }

TEST(HeadPose, DefaultCameraIsFitAnnotations) {
  const schema::Camera c = default_camera(640, 480);
  EXPECT_EQ(c.model, schema::CameraModel::kPinhole);
  EXPECT_EQ(c.focal_px, 640);
  EXPECT_EQ(c.principal_px, Eigen::Vector2d(319.5, 239.5));
  EXPECT_EQ(default_camera(480, 640).focal_px, 640);
}

TEST(HeadPose, PoseFromOpenCvEqualsProjectPoints) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::MatrixX3d& pts = tmpl().neutral;
  const cv::Matx33d k(camera().focal_px, 0, camera().principal_px.x(), 0, camera().focal_px, camera().principal_px.y(), 0, 0, 1);
  std::vector<cv::Point3d> obj;
  for (Eigen::Index i = 0; i < pts.rows(); ++i) obj.emplace_back(pts(i, 0), pts(i, 1), pts(i, 2));
  for (int trial = 0; trial < 10; ++trial) {
    // A face in front of an OpenCV camera: z forward, so tvec.z > 0; its rotation turns it to face
    // the camera (a half turn about x) and a little more.
    const Eigen::Vector3d small(0.5 * u(rng), 0.5 * u(rng), 0.3 * u(rng));
    const Eigen::Matrix3d r_cv =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() * Eigen::AngleAxisd(small.norm(), small.normalized()).toRotationMatrix();
    const Eigen::AngleAxisd aa(r_cv);
    const Eigen::Vector3d rvec = aa.axis() * aa.angle();
    const Eigen::Vector3d tvec(0.05 * u(rng), 0.05 * u(rng), 0.6 + 0.2 * u(rng));
    cv::Mat rv, tv;
    cv::eigen2cv(rvec, rv);
    cv::eigen2cv(tvec, tv);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, rv, tv, k, cv::noArray(), img);

    const schema::Pose pose = pose_from_opencv(rvec, tvec);
    EXPECT_EQ(pose.scale, 1.0);
    EXPECT_NEAR(pose.rotation.norm(), 1.0, 1e-12);
    const face::Projection ours = face::project(pts, pose, camera());
    for (Eigen::Index i = 0; i < pts.rows(); ++i) {
      ASSERT_TRUE(ours.in_front[static_cast<std::size_t>(i)]) << i;
      ASSERT_NEAR(ours.pixels(i, 0), img[static_cast<std::size_t>(i)].x, 1e-9) << i;
      ASSERT_NEAR(ours.pixels(i, 1), img[static_cast<std::size_t>(i)].y, 1e-9) << i;
    }
    // The inverse gives rvec and tvec back.
    const OpenCvExtrinsics back = opencv_from_pose(pose);
    const Eigen::AngleAxisd back_aa(Eigen::AngleAxisd(back.rvec.norm(), back.rvec.normalized()));
    EXPECT_LT(Eigen::Quaterniond(back_aa).angularDistance(Eigen::Quaterniond(aa)), 1e-12);
    EXPECT_LT((back.tvec - tvec).norm(), 1e-15);
  }
  // The identity of OpenCV (camera looking at +z_cv, the template seen from behind) is a half turn
  // about x in ours, and the OpenCV translation's z becomes our -z.
  const schema::Pose id = pose_from_opencv(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2));
  EXPECT_LT(angle_between(id.rotation, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))), 1e-12);
  EXPECT_EQ(id.translation, Eigen::Vector3d(0, 0, -2));
}

void expect_exact(const HeadPoseResult& r, const schema::Pose& truth, const Eigen::MatrixX2d& landmarks) {
  EXPECT_LT(angle_between(r.pose.rotation, truth.rotation), 1e-6);
  EXPECT_LT((r.pose.translation - truth.translation).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(r.pose.scale, 1.0);
  EXPECT_LT(r.rms_px, 1e-6);
  EXPECT_EQ(r.behind_camera, 0);
  // Reprojected with face::project, the pose lands on the landmarks.
  const Eigen::MatrixX2d again = face::project(neutral_target().points, r.pose, camera()).pixels;
  EXPECT_LT((again - landmarks).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(HeadPose, KnownPoseIsRecoveredFromExactLandmarks) {
  const schema::Pose truth = known_pose();
  const Eigen::MatrixX2d l = landmarks_at(truth, tmpl().neutral);
  for (const PnpStart start : {PnpStart::kEpnp, PnpStart::kSqpnp}) {
    HeadPoseOptions o;
    o.start = start;
    const Result<HeadPoseResult> r = estimate_head_pose(neutral_target(), l, camera(), o);
    ASSERT_TRUE(r) << r.error().message();
    expect_exact(*r, truth, l);
    EXPECT_FALSE(r->from_initial_pose);
    EXPECT_EQ(r->points, tmpl().vertex_count());
    // The FaceFrame pose: the same, float, in metres (the default template is in metres).
    EXPECT_LT(r->head_pose.rotation.cast<double>().angularDistance(truth.rotation), 1e-6);
    EXPECT_LT((r->head_pose.translation.cast<double>() - truth.translation).norm(), 1e-6);
  }
}

TEST(HeadPose, FromAGuessAndFromABadGuess) {
  const schema::Pose truth = known_pose();
  const Eigen::MatrixX2d l = landmarks_at(truth, tmpl().neutral);
  HeadPoseOptions o;
  schema::Pose guess = truth;  // last frame: 5 degrees and 2 cm away
  guess.rotation = Eigen::AngleAxisd(deg(5), Eigen::Vector3d(1, 1, 0).normalized()) * truth.rotation;
  guess.translation += Eigen::Vector3d(0.02, 0, 0.02);
  o.initial_pose = guess;
  Result<HeadPoseResult> r = estimate_head_pose(neutral_target(), l, camera(), o);
  ASSERT_TRUE(r) << r.error().message();
  expect_exact(*r, truth, l);
  EXPECT_TRUE(r->from_initial_pose);

  // A lost track: the guess faces away and sits behind the camera. The re-solve wins.
  guess.rotation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()) * truth.rotation;
  guess.translation = {0.3, 0.2, 0.5};
  o.initial_pose = guess;
  r = estimate_head_pose(neutral_target(), l, camera(), o);
  ASSERT_TRUE(r) << r.error().message();
  expect_exact(*r, truth, l);
  EXPECT_FALSE(r->from_initial_pose);
}

TEST(HeadPose, OnePixelNoiseKeepsTheRotationWithinADegree) {
  const schema::Pose truth = known_pose();
  const Eigen::MatrixX2d exact = landmarks_at(truth, tmpl().neutral);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::MatrixX2d l = exact;
    for (Eigen::Index i = 0; i < l.rows(); ++i) l.row(i) += Eigen::RowVector2d(n(rng), n(rng));
    const Result<HeadPoseResult> r = estimate_head_pose(neutral_target(), l, camera());
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_LT(angle_between(r->pose.rotation, truth.rotation), deg(1)) << "trial " << trial;
    EXPECT_LT((r->pose.translation - truth.translation).norm(), 0.01) << "trial " << trial;  // 1 cm at 60 cm
    EXPECT_NEAR(r->rms_px, std::sqrt(2.0), 0.15);                                            // the noise (1 px per axis), no more
  }
}

TEST(HeadPose, PosedShapeTargetAndVisibility) {
  const face::Weights w = {{"AU26", 0.5}, {"face_width", 0.4}};
  const Result<PoseTarget> target = pose_target(tmpl(), w);
  ASSERT_TRUE(target) << target.error().message();
  const schema::Pose truth = known_pose();
  Eigen::MatrixX2d l = landmarks_at(truth, target->points);
  HeadPoseOptions o;
  o.visible.assign(static_cast<std::size_t>(l.rows()), true);
  for (Eigen::Index i = 0; i < l.rows(); i += 2) {
    o.visible[static_cast<std::size_t>(i)] = false;
    l.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());  // unused: may be anything
  }
  const Result<HeadPoseResult> r = estimate_head_pose(*target, l, camera(), o);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_LT(angle_between(r->pose.rotation, truth.rotation), 1e-6);
  EXPECT_LT((r->pose.translation - truth.translation).norm(), 1e-6);
  EXPECT_EQ(r->points, tmpl().vertex_count() / 2);

  // Only the 68 iBUG vertices.
  o = {};
  o.vertices = tmpl().manifest.ibug68;
  const Result<HeadPoseResult> s = estimate_head_pose(*target, landmarks_at(truth, target->points), camera(), o);
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(s->points, 68);
  EXPECT_LT(angle_between(s->pose.rotation, truth.rotation), 1e-6);
}

TEST(HeadPose, UnitsBecomeMetres) {
  EXPECT_EQ(metres_per_unit("m").value(), 1.0);
  EXPECT_EQ(metres_per_unit("cm").value(), 0.01);
  EXPECT_EQ(metres_per_unit("mm").value(), 0.001);
  EXPECT_EQ(metres_per_unit("unit").value(), 1.0);  // unknown scale: taken as metres
  EXPECT_EQ(metres_per_unit("inch").error().field(), "manifest.units");

  // The default template in centimetres: the pose is in centimetres, the HeadPose in metres.
  face::FaceTemplate cm = tmpl();
  cm.manifest.units = "cm";
  cm.neutral *= 100;
  for (face::Morph& m : cm.morphs) m.deltas *= 100;
  const Result<PoseTarget> target = pose_target(cm);
  ASSERT_TRUE(target) << target.error().message();
  EXPECT_EQ(target->metres_per_unit, 0.01);
  schema::Pose truth_cm = known_pose();
  truth_cm.translation *= 100;
  const Result<HeadPoseResult> r = estimate_head_pose(*target, landmarks_at(truth_cm, cm.neutral), camera());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_LT((r->pose.translation - truth_cm.translation).norm(), 1e-4);
  EXPECT_LT((r->head_pose.translation.cast<double>() - known_pose().translation).norm(), 1e-6);

  cm.manifest.units = "furlong";
  EXPECT_EQ(pose_target(cm).error().field(), "manifest.units");
  EXPECT_EQ(pose_target(tmpl(), {{"no_such_shape", 1}}).error().kind(), ErrorKind::kInvalid);
}

TEST(HeadPose, BadInputsAreRefusedNamingTheField) {
  const Eigen::MatrixX2d l = landmarks_at(known_pose(), tmpl().neutral);
  const auto field_of = [&](const PoseTarget& t, const Eigen::MatrixX2d& lm, const schema::Camera& c, const HeadPoseOptions& o) {
    const Result<HeadPoseResult> r = estimate_head_pose(t, lm, c, o);
    if (r) return std::string("(accepted)");
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(r.error().source(), "estimate_head_pose");
    return r.error().field();
  };
  const PoseTarget& t = neutral_target();
  const HeadPoseOptions none;
  EXPECT_EQ(field_of(t, l.topRows(100), camera(), none), "landmarks");
  Eigen::MatrixX2d bad = l;
  bad(3, 0) = std::nan("");
  EXPECT_EQ(field_of(t, bad, camera(), none), "landmarks[3]");
  PoseTarget bad_t = t;
  bad_t.points(7, 2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(field_of(bad_t, l, camera(), none), "target.points[7]");
  bad_t = t;
  bad_t.metres_per_unit = 0;
  EXPECT_EQ(field_of(bad_t, l, camera(), none), "target.metres_per_unit");
  EXPECT_EQ(field_of(PoseTarget{}, Eigen::MatrixX2d(0, 2), camera(), none), "target.points");
  schema::Camera c = camera();
  c.model = schema::CameraModel::kWeakPerspective;
  EXPECT_EQ(field_of(t, l, c, none), "camera.model");
  c = camera();
  c.focal_px = -5;
  EXPECT_EQ(field_of(t, l, c, none), "camera.focal_px");
  c = camera();
  c.principal_px.y() = std::nan("");
  EXPECT_EQ(field_of(t, l, c, none), "camera.principal_px");

  HeadPoseOptions o;
  o.vertices = {0, 1, 2, 3, 4};  // fewer than 6
  EXPECT_EQ(field_of(t, l, camera(), o), "options.vertices");
  o.vertices = {0, 1, 2, 3, 4, 5, 5};
  EXPECT_EQ(field_of(t, l, camera(), o), "options.vertices[6]");
  o.vertices = {0, 1, 2, 3, 4, -1};
  EXPECT_EQ(field_of(t, l, camera(), o), "options.vertices[5]");
  o = {};
  o.visible.assign(static_cast<std::size_t>(l.rows()), false);
  for (int i = 0; i < 5; ++i) o.visible[static_cast<std::size_t>(100 * i)] = true;
  EXPECT_EQ(field_of(t, l, camera(), o), "options.visible");
  o.visible.resize(10);
  EXPECT_EQ(field_of(t, l, camera(), o), "options.visible");
  // Six points are too few only when the landmarks themselves are fewer.
  PoseTarget five;
  five.points = t.points.topRows(5);
  EXPECT_EQ(field_of(five, l.topRows(5), camera(), none), "landmarks");
  o = {};
  schema::Pose guess = known_pose();
  guess.scale = 2;
  o.initial_pose = guess;
  EXPECT_EQ(field_of(t, l, camera(), o), "options.initial_pose.scale");
  guess.scale = 1;
  guess.rotation.coeffs().setZero();
  o.initial_pose = guess;
  EXPECT_EQ(field_of(t, l, camera(), o), "options.initial_pose.rotation");
  guess = known_pose();
  guess.translation.x() = std::nan("");
  o.initial_pose = guess;
  EXPECT_EQ(field_of(t, l, camera(), o), "options.initial_pose");
  o = {};
  o.reinitialise_above_px = std::nan("");
  EXPECT_EQ(field_of(t, l, camera(), o), "options.reinitialise_above_px");

  // Degenerate points (all on one line) are an error from OpenCV, caught, or a bad fit; never a crash.
  PoseTarget line;
  line.points = Eigen::MatrixX3d::Zero(20, 3);
  for (int i = 0; i < 20; ++i) line.points(i, 0) = 0.01 * i;
  Eigen::MatrixX2d line_px(20, 2);
  for (int i = 0; i < 20; ++i) line_px.row(i) << 300 + i, 240;
  const Result<HeadPoseResult> d = estimate_head_pose(line, line_px, camera());
  if (!d) {
    EXPECT_EQ(d.error().field(), "landmarks");
  }

  EXPECT_EQ(field_of(t, l, camera(), none), "(accepted)");
}

// The per-frame loop of a capturer, on one still frame: the pose against the shape of the last
// weights (first the neutral, which the open jaw biases by about 0.4 degrees), then the expression
// at that pose. The alternation converges (about 0.6x per round; in a video the frames supply the
// rounds): after 12 rounds the pose is within 0.01 degrees and the weights within 0.02.
TEST(HeadPose, PoseThenExpressionConverges) {
  const face::Weights truth = {{"AU12_L", 0.6}, {"AU26", 0.4}};
  const Eigen::MatrixX2d l = landmarks_at(known_pose(), face::evaluate_shape(tmpl(), truth).value());
  const face::ExpressionBasis basis = face::make_expression_basis(tmpl()).value();
  face::Weights w;
  std::optional<schema::Pose> last;
  double first_error = 0;
  for (int round = 0; round < 12; ++round) {
    HeadPoseOptions o;
    o.initial_pose = last;
    const Result<HeadPoseResult> pose = estimate_head_pose(pose_target(tmpl(), w).value(), l, camera(), o);
    ASSERT_TRUE(pose) << pose.error().message();
    const Result<face::ExpressionFit> e = face::solve_expression_weights(basis, l, pose->pose, camera());
    ASSERT_TRUE(e) << e.error().message();
    if (round == 0) first_error = angle_between(pose->pose.rotation, known_pose().rotation);
    w = e->weights;
    last = pose->pose;
  }
  EXPECT_GT(first_error, deg(0.1));
  EXPECT_LT(angle_between(last->rotation, known_pose().rotation), deg(0.01));
  for (const auto& [name, v] : w) {
    const auto it = truth.find(name);
    EXPECT_NEAR(v, it == truth.end() ? 0.0 : it->second, 0.02) << name;
  }
}

}  // namespace
}  // namespace avateer::tracker
