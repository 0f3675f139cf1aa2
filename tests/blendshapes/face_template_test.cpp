#include <gtest/gtest.h>

#include "avateer/blendshapes/face_template.h"

namespace avateer::face {
namespace {

// Four vertices: a square in the z = 0 plane, two triangles facing +Z.
FaceTemplate square() {
  FaceTemplate t;
  t.manifest.id = "square";
  t.manifest.mesh_file = "square.glb";
  t.manifest.vertex_count = 4;
  t.manifest.groups = {{"left", {1, 2}}, {"right", {0, 3}}, {"all", {0, 1, 2, 3}}};
  t.manifest.symmetry = {1, 0, 3, 2};
  t.manifest.blendshapes = {
      {"AU12_L", schema::BlendshapeGroup::kExpression, {"left"}, {}},
      {"AU12_R", schema::BlendshapeGroup::kExpression, {"right"}, {}},
      {"smile", schema::BlendshapeGroup::kFap, {"all"}, {{"AU12_L", 0.5}, {"AU12_R", 0.25}}},
  };
  t.neutral.resize(4, 3);
  t.neutral << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  t.triangles.resize(2, 3);
  t.triangles << 0, 1, 2, 0, 2, 3;
  t.uvs.resize(4, 2);
  t.uvs << 0, 0, 1, 0, 1, 1, 0, 1;
  t.uv_triangles = t.triangles;
  Eigen::MatrixX3d up = Eigen::MatrixX3d::Zero(4, 3);
  up(1, 1) = up(2, 1) = 0.1;
  Eigen::MatrixX3d up_r = Eigen::MatrixX3d::Zero(4, 3);
  up_r(0, 1) = up_r(3, 1) = 0.1;
  t.morphs = {{"AU12_L", up}, {"AU12_R", up_r}};
  return t;
}

TEST(FaceTemplate, ZeroWeightsGiveTheNeutralMesh) {
  const FaceTemplate t = square();
  ASSERT_TRUE(validate(t)) << validate(t).error().message();
  EXPECT_EQ(evaluate_shape(t, {}).value(), t.neutral);
  EXPECT_EQ(evaluate_shape(t, {{"AU12_L", 0.0}, {"smile", 0.0}}).value(), t.neutral);
}

TEST(FaceTemplate, WeightsAndCombinationsAddTheirDeltas) {
  const FaceTemplate t = square();
  const Eigen::MatrixX3d a = evaluate_shape(t, {{"AU12_L", 1.0}}).value();
  EXPECT_DOUBLE_EQ(a(1, 1), -1 + 0.1);
  EXPECT_DOUBLE_EQ(a(0, 1), -1);
  // smile = 0.5 AU12_L + 0.25 AU12_R; at weight 2 that is AU12_L 1 and AU12_R 0.5.
  const Eigen::MatrixX3d s = evaluate_shape(t, {{"smile", 2.0}}).value();
  EXPECT_DOUBLE_EQ(s(2, 1), 1 + 0.1);
  EXPECT_DOUBLE_EQ(s(3, 1), 1 + 0.05);
  const Weights e = expand_weights(t, {{"smile", 2.0}, {"AU12_R", 0.5}}).value();
  EXPECT_DOUBLE_EQ(e.at("AU12_L"), 1.0);
  EXPECT_DOUBLE_EQ(e.at("AU12_R"), 1.0);
  EXPECT_FALSE(e.count("smile"));
}

TEST(FaceTemplate, OffsetsMoveSingleVertices) {
  const FaceTemplate t = square();
  const Eigen::MatrixX3d v = evaluate_shape(t, {}, {{2, {0.0, 0.0, 0.5}}}).value();
  EXPECT_DOUBLE_EQ(v(2, 2), 0.5);
  EXPECT_DOUBLE_EQ(v(1, 2), 0.0);
  EXPECT_FALSE(evaluate_shape(t, {}, {{9, {0.0, 0.0, 0.5}}}));
}

TEST(FaceTemplate, UnknownWeightsAndInconsistentTemplatesAreRefused) {
  FaceTemplate t = square();
  auto r = evaluate_shape(t, {{"AU99", 1.0}});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().field().find("AU99"), std::string::npos);
  t.morphs.pop_back();
  EXPECT_FALSE(validate(t));  // AU12_R has no morph
  t = square();
  t.morphs[0].deltas.conservativeResize(3, 3);
  EXPECT_FALSE(validate(t));
  t = square();
  t.triangles(1, 2) = 4;
  EXPECT_FALSE(validate(t));
}

TEST(FaceTemplate, PerVertexUvsAndSeams) {
  FaceTemplate t = square();
  EXPECT_EQ(per_vertex_uvs(t).value(), t.uvs);
  // A seam: vertex 0 takes another uv on the second triangle.
  t.uvs.conservativeResize(5, 2);
  t.uvs.row(4) << 0.5, 0.5;
  t.uv_triangles(1, 0) = 4;
  auto r = per_vertex_uvs(t);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("vertex 0"), std::string::npos);
}

}  // namespace
}  // namespace avateer::face
