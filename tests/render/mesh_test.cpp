// MeshData checks and vertex normals.
#include <gtest/gtest.h>

#include <limits>

#include "avateer/render/mesh.h"
#include "render_test_support.h"

namespace avateer::render {
namespace {

using render::testing::rect;

TEST(Mesh, AValidQuadPasses) {
  const Status s = validate_mesh(rect(-1, -1, 1, 1));
  EXPECT_TRUE(s) << s.error().message();
}

TEST(Mesh, EmptyPositionsAreRefused) {
  MeshData m;
  const Status s = validate_mesh(m, "empty.mesh");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(s.error().source(), "empty.mesh");
  EXPECT_EQ(s.error().field(), "positions");
}

TEST(Mesh, AnAttributeWithTheWrongRowCountIsNamed) {
  MeshData m = rect(-1, -1, 1, 1);
  m.uvs.resize(3, 2);
  m.uvs.setZero();
  const Status s = validate_mesh(m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "uvs");
  EXPECT_NE(s.error().what().find("0 or 4 rows"), std::string::npos) << s.error().message();
  EXPECT_NE(s.error().what().find("found 3"), std::string::npos) << s.error().message();
}

TEST(Mesh, AnIndexOutOfRangeIsNamed) {
  MeshData m = rect(-1, -1, 1, 1);
  m.indices[4] = 4;
  const Status s = validate_mesh(m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "indices[4]");
  EXPECT_NE(s.error().what().find("below 4"), std::string::npos) << s.error().message();
}

TEST(Mesh, IndicesMustMakeWholePrimitives) {
  MeshData m = rect(-1, -1, 1, 1);
  m.indices.pop_back();
  EXPECT_FALSE(validate_mesh(m));
  m.primitive = Primitive::kLines;  // 5 indices: not pairs either
  EXPECT_FALSE(validate_mesh(m));
  m.primitive = Primitive::kPoints;
  EXPECT_TRUE(validate_mesh(m));
  // No indices: the vertex count itself must be a whole number of triangles.
  MeshData loose = rect(-1, -1, 1, 1);
  loose.indices.clear();
  const Status s = validate_mesh(loose);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().what().find("4 vertices and no indices"), std::string::npos) << s.error().message();
}

TEST(Mesh, NonFiniteValuesAreNamed) {
  MeshData m = rect(-1, -1, 1, 1);
  m.colors = VertexColors::Ones(4, 4);
  m.colors(2, 1) = std::numeric_limits<float>::quiet_NaN();
  const Status s = validate_mesh(m);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "colors[2][1]");
}

TEST(Mesh, NormalsOfAFlatCounterClockwiseQuadPointAtTheViewer) {
  const MeshData m = rect(-1, -1, 1, 1);
  const VertexNormals n = compute_vertex_normals(m.positions, m.indices);
  ASSERT_EQ(n.rows(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(n.row(i).isApprox(Eigen::RowVector3f(0, 0, 1))) << n.row(i);
}

TEST(Mesh, NormalsAreAreaWeightedAndUnusedVerticesGetPlusZ) {
  // Two triangles sharing vertex 0: one in the XY plane (area 2, normal +Z), one in the XZ plane
  // (area 0.5, normal -Y). Vertex 0's normal is their area-weighted mean: (0, -0.5, 2) / |.|.
  VertexPositions p(6, 3);
  p << 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 1, 1, 0, 0, 5, 5, 5;
  const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 4, 3};
  const VertexNormals n = compute_vertex_normals(p, idx);
  const Eigen::RowVector3f expected = Eigen::RowVector3f(0, -0.5f, 2).normalized();
  EXPECT_TRUE(n.row(0).isApprox(expected, 1e-6f)) << n.row(0);
  EXPECT_TRUE(n.row(1).isApprox(Eigen::RowVector3f(0, 0, 1))) << n.row(1);
  EXPECT_TRUE(n.row(3).isApprox(Eigen::RowVector3f(0, -1, 0))) << n.row(3);
  EXPECT_TRUE(n.row(5).isApprox(Eigen::RowVector3f(0, 0, 1))) << n.row(5);  // in no triangle
}

TEST(Mesh, TheUnitQuadIsTexturedByItsOwnCoordinatesAndMapsOntoARectangle) {
  const MeshData q = unit_quad();
  const Status s = validate_mesh(q);
  ASSERT_TRUE(s) << s.error().message();
  ASSERT_EQ(q.positions.rows(), 4);
  EXPECT_EQ(q.indices.size(), 6u);
  EXPECT_EQ(q.normals.rows(), 0);
  EXPECT_EQ(q.colors.rows(), 0);
  EXPECT_EQ(q.positions.col(2), Eigen::VectorXf::Zero(4));
  EXPECT_EQ(q.uvs, q.positions.leftCols<2>());  // (0, 0), the image's top-left, at the origin
  EXPECT_EQ(q.positions.leftCols<2>().colwise().minCoeff(), Eigen::RowVector2f(0, 0));
  EXPECT_EQ(q.positions.leftCols<2>().colwise().maxCoeff(), Eigen::RowVector2f(1, 1));
  const Eigen::Matrix4f m = quad_to_rect(20, 8, 100, 50);
  EXPECT_EQ((m * Eigen::Vector4f(0, 0, 0, 1)), Eigen::Vector4f(20, 8, 0, 1));
  EXPECT_EQ((m * Eigen::Vector4f(1, 1, 0, 1)), Eigen::Vector4f(120, 58, 0, 1));
  EXPECT_EQ((m * Eigen::Vector4f(1, 0, 0.5f, 1)), Eigen::Vector4f(120, 8, 0.5f, 1));  // z kept
}

}  // namespace
}  // namespace avateer::render
