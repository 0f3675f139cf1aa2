// The index-invariant flip: formulas by hand, the flipped state reprojects onto the flipped
// landmarks, and flipping twice gives the original.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "avateer/blendshapes/flip.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/symmetry.h"
#include "symmetry_test_meshes.h"

namespace avateer::face {
namespace {

const Eigen::Matrix3d kS = Eigen::Vector3d(-1, 1, 1).asDiagonal();

TEST(Flip, HandMadeLandmarksWeightsAndOffsets) {
  schema::AnnotatedFace f;
  f.landmarks.resize(3, 2);
  f.landmarks << 1, 2, 3, 4, 5, 6;
  f.visible = {true, false, true};
  f.weights = {{"AU12_L", 0.3}, {"AU12_R", 0.1}, {"AU26", 0.5}};
  f.offsets = {{0, Eigen::Vector3d(0.1, 0.2, 0.3)}, {1, Eigen::Vector3d(-0.5, 0, 1)}};
  f.camera.principal_px = {4.25, 3};
  const std::vector<std::optional<int>> sym = {2, 1, 0};
  const schema::AnnotatedFace m = flip_face(f, sym, 10, {"a.avateer.json", 2}).value();
  Eigen::MatrixX2d expected(3, 2);
  expected << 9 - 5, 6, 9 - 3, 4, 9 - 1, 2;  // (W - 1 - x[sym(i)], y[sym(i)])
  EXPECT_EQ(m.landmarks, expected);
  EXPECT_EQ(m.visible, (std::vector<bool>{true, false, true}));
  EXPECT_EQ(m.weights, (std::map<std::string, double>{{"AU12_R", 0.3}, {"AU12_L", 0.1}, {"AU26", 0.5}}));
  ASSERT_EQ(m.offsets.size(), 2u);  // vertex 0's offset moves to vertex 2; sorted by vertex
  EXPECT_EQ(m.offsets[0].vertex, 1);
  EXPECT_EQ(m.offsets[0].delta, Eigen::Vector3d(0.5, 0, 1));
  EXPECT_EQ(m.offsets[1].vertex, 2);
  EXPECT_EQ(m.offsets[1].delta, Eigen::Vector3d(-0.1, 0.2, 0.3));
  EXPECT_EQ(m.camera.principal_px, Eigen::Vector2d(9 - 4.25, 3));
  ASSERT_TRUE(m.flipped_from);
  EXPECT_EQ(*m.flipped_from, (schema::FlipSource{"a.avateer.json", 2}));
  // A flip of a flip is the original face: flipped_from is cleared, and these values are exact.
  EXPECT_EQ(flip_face(m, sym, 10, {"a_flip.avateer.json", 2}).value(), f);
}

// The quaternion rule (w, x, y, z) -> (w, x, -y, -z) is the matrix S R S.
TEST(Flip, PoseIsConjugatedByTheMirror) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    schema::Pose p;
    p.rotation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    p.translation = {u(rng), u(rng), u(rng)};
    p.scale = 1 + 0.5 * u(rng);
    const schema::Pose m = flip_pose(p);
    const Eigen::Matrix3d r = p.rotation.toRotationMatrix();
    EXPECT_LT((m.rotation.toRotationMatrix() - kS * r * kS).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(m.translation, kS * p.translation);
    EXPECT_EQ(m.scale, p.scale);
    EXPECT_EQ(flip_pose(m), p);  // negations are exact
  }
}

// A symmetric template: the grid (symmetric about x = 0) with a left/right morph pair whose deltas
// mirror each other through the map, and a symmetric morph.
struct SymmetricTemplate {
  Eigen::MatrixX3d neutral;
  std::map<std::string, Eigen::MatrixX3d> morphs;
  std::vector<std::optional<int>> symmetry;
};

SymmetricTemplate make_template(std::mt19937& rng) {
  const testmesh::Grid g = testmesh::symmetric_grid(6, 8, true, 77);
  SymmetricTemplate t;
  t.neutral = g.mesh.vertices;
  t.symmetry = compute_symmetry(g.mesh.vertices, g.mesh.triangles).value().map;
  EXPECT_EQ(t.symmetry, g.truth);
  const Eigen::Index n = t.neutral.rows();
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::MatrixX3d left = Eigen::MatrixX3d::Zero(n, 3), jaw = Eigen::MatrixX3d::Zero(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (t.neutral(i, 0) > 0) left.row(i) << u(rng), u(rng), u(rng);  // the face's own left: +X
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const int s = *t.symmetry[static_cast<std::size_t>(i)];
    if (s < i) continue;
    jaw.row(i) << u(rng), u(rng), u(rng);
    if (s == i) jaw(i, 0) = 0;  // a symmetric shape does not move the midline sideways
    jaw.row(s) = (kS * jaw.row(i).transpose()).transpose();
  }
  Eigen::MatrixX3d right(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) right.row(i) = (kS * left.row(*t.symmetry[static_cast<std::size_t>(i)]).transpose()).transpose();
  t.morphs = {{"AU12_L", left}, {"AU12_R", right}, {"AU26", jaw}};
  return t;
}

Eigen::MatrixX3d shape_of(const SymmetricTemplate& t, const schema::AnnotatedFace& f) {
  Eigen::MatrixX3d v = t.neutral;
  for (const auto& [name, w] : f.weights) v += w * t.morphs.at(name);
  for (const schema::VertexOffset& o : f.offsets) v.row(o.vertex) += o.delta.transpose();
  return v;
}

TEST(Flip, FlippedLandmarksAreTheProjectionOfTheFlippedState) {
  std::mt19937 rng(2024);
  const SymmetricTemplate t = make_template(rng);
  const int n = static_cast<int>(t.neutral.rows());
  std::uniform_real_distribution<double> u(-1, 1);
  std::bernoulli_distribution coin(0.5);
  const int width = 640;
  for (int trial = 0; trial < 40; ++trial) {
    schema::AnnotatedFace f;
    f.pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    f.pose.translation = {0.3 * u(rng), 0.3 * u(rng), -4 + u(rng)};
    f.pose.scale = 1 + 0.3 * u(rng);
    f.camera.model = trial % 3 == 0 ? schema::CameraModel::kWeakPerspective : schema::CameraModel::kPinhole;
    f.camera.focal_px = f.camera.model == schema::CameraModel::kPinhole ? 900 + 200 * u(rng) : 150 + 30 * u(rng);
    f.camera.principal_px = {319.5 + 40 * u(rng), 239.5 + 30 * u(rng)};
    f.weights = {{"AU12_L", 0.5 + 0.5 * u(rng)}, {"AU26", 0.5 * u(rng)}};
    if (coin(rng)) f.weights["AU12_R"] = 0.2 * u(rng);
    for (int v = 0; v < n; ++v) {  // left/right-asymmetric edits
      if (coin(rng) && coin(rng)) f.offsets.push_back({v, Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng))});
    }
    f.landmarks = project(shape_of(t, f), f.pose, f.camera).pixels;
    for (int v = 0; v < n; ++v) f.visible.push_back(coin(rng));
    f.origin = schema::AnnotationOrigin::kAutoFit;
    f.edit_seconds = 12.5;

    const schema::AnnotatedFace m = flip_face(f, t.symmetry, width, {"p.avateer.json", 0}).value();
    const Eigen::MatrixX2d reprojected = project(shape_of(t, m), m.pose, m.camera).pixels;
    ASSERT_LT((reprojected - m.landmarks).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    for (int v = 0; v < n; ++v) EXPECT_EQ(m.visible[v], f.visible[*t.symmetry[v]]);
    EXPECT_EQ(m.origin, f.origin);
    EXPECT_EQ(m.edit_seconds, f.edit_seconds);

    // Twice is the original: exact except landmark x and cx (W - 1 - x rounds), within 2 ulp.
    const schema::AnnotatedFace back = flip_face(m, t.symmetry, width, {"p_flip.avateer.json", 0}).value();
    for (int v = 0; v < n; ++v) {
      const double ulp =
          std::nextafter(std::max(std::abs(f.landmarks(v, 0)), width - 1.0), 1e300) - std::max(std::abs(f.landmarks(v, 0)), width - 1.0);
      EXPECT_LE(std::abs(back.landmarks(v, 0) - f.landmarks(v, 0)), 2 * ulp) << v;
      EXPECT_EQ(back.landmarks(v, 1), f.landmarks(v, 1));
    }
    EXPECT_LE(std::abs(back.camera.principal_px.x() - f.camera.principal_px.x()), 1e-12);
    schema::AnnotatedFace same = back;
    same.landmarks.col(0) = f.landmarks.col(0);
    same.camera.principal_px.x() = f.camera.principal_px.x();
    EXPECT_EQ(same, f);
  }
}

TEST(Flip, TwiceIsBitExactForRepresentableCoordinates) {
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> quarter(-400, 4000);
  schema::AnnotatedFace f;
  const int n = 50;
  f.landmarks.resize(n, 2);
  for (int v = 0; v < n; ++v) f.landmarks.row(v) << quarter(rng) / 4.0, quarter(rng) / 4.0;
  f.visible.assign(n, true);
  f.camera.principal_px = {511.5, 383.5};
  f.pose.rotation = Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized();
  f.pose.translation = {0.01, -0.02, -0.7};
  std::vector<std::optional<int>> sym(n);
  for (int v = 0; v < n; ++v) sym[v] = n - 1 - v;
  const schema::AnnotatedFace m = flip_face(f, sym, 1024, {"x.avateer.json", 0}).value();
  EXPECT_EQ(flip_face(m, sym, 1024, {"x_flip.avateer.json", 0}).value(), f);
}

TEST(Flip, UnmatchedVerticesAreRefusedUnlessMappedToThemselves) {
  schema::AnnotatedFace f;
  f.landmarks.resize(4, 2);
  f.landmarks << 0, 0, 1, 1, 2, 2, 3, 3;
  f.visible.assign(4, true);
  const std::vector<std::optional<int>> sym = {1, 0, std::nullopt, std::nullopt};
  const Result<schema::AnnotatedFace> r = flip_face(f, sym, 100, {"a.avateer.json", 0});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "symmetry");
  EXPECT_NE(r.error().what().find("2 vertices have no mirror partner (2, 3)"), std::string::npos) << r.error().message();
  FlipOptions self;
  self.unmatched_to_self = true;
  const schema::AnnotatedFace m = flip_face(f, sym, 100, {"a.avateer.json", 0}, self).value();
  EXPECT_EQ(m.landmarks.row(2), Eigen::RowVector2d(97, 2));
  EXPECT_EQ(m.landmarks.row(0), Eigen::RowVector2d(98, 1));
  EXPECT_EQ(flip_map(sym, self).value(), (std::vector<int>{1, 0, 2, 3}));
}

TEST(Flip, RefusesInconsistentInput) {
  schema::AnnotatedFace f;
  f.landmarks = Eigen::MatrixX2d::Zero(3, 2);
  f.visible.assign(3, true);
  const std::vector<std::optional<int>> ok = {2, 1, 0};

  Result<schema::AnnotatedFace> r = flip_face(f, {1, 2, 0}, 10, {});  // 0 -> 1 -> 2: not an involution
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "symmetry[0]");
  EXPECT_NE(r.error().what().find("not an involution"), std::string::npos);
  r = flip_face(f, {2, 1, 5}, 10, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "symmetry[2]");
  r = flip_face(f, {}, 10, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "symmetry");
  r = flip_face(f, {1, 0}, 10, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "landmarks");
  r = flip_face(f, ok, 0, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "image_width");
  schema::AnnotatedFace g = f;
  g.visible.pop_back();
  r = flip_face(g, ok, 10, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "visible");
  g = f;
  g.offsets = {{3, Eigen::Vector3d::Zero()}};
  r = flip_face(g, ok, 10, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "offsets[0]");
}

TEST(Flip, WholeAnnotation) {
  schema::Annotation a;
  a.image = {"photos/p1.jpg", 640, 480, std::string(64, 'a')};
  a.template_ref = {"grid", 3};
  schema::AnnotatedFace f;
  f.landmarks.resize(3, 2);
  f.landmarks << 10, 20, 30, 40, 50, 60;
  f.visible = {true, true, false};
  f.camera.principal_px = {319.5, 239.5};
  a.faces = {f, f};
  a.faces[1].landmarks.array() += 100;
  ASSERT_TRUE(schema::validate(a)) << schema::validate(a).error().message();
  const std::vector<std::optional<int>> sym = {2, 1, 0};
  const std::string sha(64, 'b');
  const schema::Annotation m = flip_annotation(a, "photos/p1.avateer.json", sym, sha).value();
  EXPECT_EQ(m.image.path, schema::flipped_image_path("photos/p1.jpg").string());
  EXPECT_EQ(m.image.path, "photos/p1_flip.jpg");
  EXPECT_EQ(m.image.width, 640);
  EXPECT_EQ(m.image.height, 480);
  EXPECT_EQ(m.image.sha256, sha);
  EXPECT_EQ(m.template_ref, a.template_ref);
  ASSERT_EQ(m.faces.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(m.faces[k], flip_face(a.faces[k], sym, 640, {"photos/p1.avateer.json", k}).value());
    EXPECT_EQ(*m.faces[k].flipped_from, (schema::FlipSource{"photos/p1.avateer.json", k}));
  }
  EXPECT_TRUE(schema::validate(m)) << schema::validate(m).error().message();
  EXPECT_TRUE(flip_annotation(a, "photos/p1.avateer.json", sym).value().image.sha256.empty());

  const schema::Annotation back = flip_annotation(m, "photos/p1_flip.avateer.json", sym, a.image.sha256).value();
  EXPECT_EQ(back.faces, a.faces);
  EXPECT_EQ(back.image.path, "photos/p1_flip_flip.jpg");  // the caller names files

  const Result<schema::Annotation> wrong = flip_annotation(a, "p.avateer.json", {1, 0});
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().field(), "template.vertex_count");
  schema::Annotation bad = a;
  bad.faces[1].visible.pop_back();
  const Result<schema::Annotation> e = flip_annotation(bad, "p.avateer.json", sym);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().field(), "faces[1].visible");
}

}  // namespace
}  // namespace avateer::face
