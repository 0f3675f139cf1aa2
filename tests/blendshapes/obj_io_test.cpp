// The OBJ reader and writer (obj_io.h): exact round trips, every face form, negative indices,
// fan triangulation, CRLF, and malformed input refused with the line and the field named; and
// load_obj_template (a neutral OBJ plus one OBJ per blendshape).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "avateer/blendshapes/obj_io.h"
#include "avateer/data_schema/files.h"
#include "testing.h"

namespace avateer::face {
namespace {

ObjMesh parse_ok(const std::string& text) {
  auto m = parse_obj(text, "test.obj");
  EXPECT_TRUE(m) << m.error().message();
  return m ? *m : ObjMesh{};
}

Error parse_error(const std::string& text, const ObjReadOptions& options = {}) {
  auto m = parse_obj(text, "test.obj", options);
  EXPECT_FALSE(m) << "accepted:\n" << text;
  return m ? Error(ErrorKind::kIo, "", "", "accepted") : m.error();
}

Eigen::MatrixX3i tri(std::initializer_list<std::array<int, 3>> rows) {
  Eigen::MatrixX3i t(static_cast<Eigen::Index>(rows.size()), 3);
  Eigen::Index r = 0;
  for (const auto& row : rows) t.row(r++) << row[0], row[1], row[2];
  return t;
}

// A mesh whose numbers need all 17 significant digits, or are extreme.
ObjMesh awkward_mesh() {
  ObjMesh m;
  m.positions.resize(4, 3);
  m.positions << 0.1, 1.0 / 3.0, -2.0 / 7.0,          //
      123456789.123456789, -1e-300, 5e-324,           //
      -0.0, std::nextafter(1.0, 2.0), 6.02214076e23,  //
      std::numeric_limits<double>::max(), std::numeric_limits<double>::min(), -1.5;
  m.uvs.resize(3, 2);
  m.uvs << 0.25, 0.75, 1.0 / 3.0, 0.1, 0.999999999999, 1e-17;
  m.normals.resize(2, 3);
  m.normals << 0, 0, 1, 0.6, 0.8, 0;
  m.triangles = tri({{0, 1, 2}, {0, 2, 3}});
  m.uv_triangles = tri({{2, 1, 0}, {2, 0, 1}});
  m.normal_triangles = tri({{0, 0, 0}, {1, 1, 0}});
  return m;
}

TEST(ObjIo, RoundTripIsExactForEveryForm) {
  const ObjMesh full = awkward_mesh();
  for (int form = 0; form < 4; ++form) {
    ObjMesh m = full;
    if (!(form & 1)) m.uv_triangles.resize(0, 3);
    if (!(form & 2)) m.normal_triangles.resize(0, 3);
    auto text = format_obj(m);
    ASSERT_TRUE(text) << text.error().message();
    auto back = parse_obj(*text, "round-trip.obj");
    ASSERT_TRUE(back) << back.error().message() << "\n" << *text;
    EXPECT_TRUE(*back == m) << "form " << form << "\n" << *text;
    // Bit for bit, not just ==: -0.0 stays -0.0.
    EXPECT_TRUE(std::signbit(back->positions(2, 0)));
  }
}

TEST(ObjIo, WriteObjThenReadObj) {
  testing::ScratchDir dir;
  const ObjMesh m = awkward_mesh();
  ASSERT_TRUE(write_obj(dir / "m.obj", m));
  auto back = read_obj(dir / "m.obj");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_TRUE(*back == m);
}

TEST(ObjIo, FaceForms) {
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvn 0 0 -1\n";
  const ObjMesh plain = parse_ok(verts + "f 1 2 3\n");
  EXPECT_EQ(plain.triangles, tri({{0, 1, 2}}));
  EXPECT_EQ(plain.uv_triangles.rows(), 0);
  EXPECT_EQ(plain.normal_triangles.rows(), 0);
  EXPECT_EQ(plain.uvs.rows(), 3);  // vt lines are kept even when no face uses them

  const ObjMesh uv = parse_ok(verts + "f 1/3 2/1 3/2\n");
  EXPECT_EQ(uv.triangles, tri({{0, 1, 2}}));
  EXPECT_EQ(uv.uv_triangles, tri({{2, 0, 1}}));
  EXPECT_EQ(uv.normal_triangles.rows(), 0);

  const ObjMesh normal = parse_ok(verts + "f 1//2 2//2 3//1\n");
  EXPECT_EQ(normal.uv_triangles.rows(), 0);
  EXPECT_EQ(normal.normal_triangles, tri({{1, 1, 0}}));

  const ObjMesh all = parse_ok(verts + "f 3/1/1 1/2/2 2/3/1\n");
  EXPECT_EQ(all.triangles, tri({{2, 0, 1}}));
  EXPECT_EQ(all.uv_triangles, tri({{0, 1, 2}}));
  EXPECT_EQ(all.normal_triangles, tri({{0, 1, 0}}));
  EXPECT_EQ(all.normals.row(1), Eigen::RowVector3d(0, 0, -1));
}

TEST(ObjIo, NegativeIndicesCountBackFromTheLine) {
  // -1 is the last vertex defined ABOVE the face, not the last of the file.
  const ObjMesh m = parse_ok(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 1\n"
      "f -3/-2 -2/-1 -1/-1\n"
      "v 5 5 5\n");
  EXPECT_EQ(m.triangles, tri({{0, 1, 2}}));
  EXPECT_EQ(m.uv_triangles, tri({{0, 1, 1}}));
  const ObjMesh later = parse_ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf -1 -2 -3\nf 4 -4 2\n");
  EXPECT_EQ(later.triangles, tri({{3, 2, 1}, {3, 0, 1}}));
}

TEST(ObjIo, PolygonsAreFansAroundTheirFirstCorner) {
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n";
  const ObjMesh quad = parse_ok(verts + "f 1 2 3 4\n");
  EXPECT_EQ(quad.triangles, tri({{0, 1, 2}, {0, 2, 3}}));
  const ObjMesh pentagon = parse_ok(verts + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0 0.5\nf 1/5 2/4 3/3 4/2 5/1\n");
  EXPECT_EQ(pentagon.triangles, tri({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
  EXPECT_EQ(pentagon.uv_triangles, tri({{4, 3, 2}, {4, 2, 1}, {4, 1, 0}}));
}

TEST(ObjIo, CrlfCommentsTabsAndIgnoredStatements) {
  const std::string lf =
      "# a face\nmtllib face.mtl\no Face\ng head\ns 1\nusemtl skin\n"
      "v 0 0 0\nv 1 0 0  # trailing comment\nv\t0\t1\t0\n\n   \nvt 0.5 0.5\nf 1/1 2/1 3/1\n";
  std::string crlf;
  for (char c : lf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const ObjMesh a = parse_ok(lf);
  const ObjMesh b = parse_ok(crlf);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.positions.rows(), 3);
  EXPECT_EQ(a.positions.row(2), Eigen::RowVector3d(0, 1, 0));
  EXPECT_EQ(a.triangles, tri({{0, 1, 2}}));
  // No final newline, and a CRLF file ending in "\r".
  EXPECT_TRUE(parse_ok("v 1 2 3\r") == parse_ok("v 1 2 3"));
}

TEST(ObjIo, VertexWeightsAndColoursAreDropped) {
  const ObjMesh m = parse_ok("v 1 2 3 1.0\nv 4 5 6 0.1 0.2 0.3\nv 7 8 9 0.5 0.5 0.5 1\nvt 0.25\nvt 0.5 0.75 0\nv +1 -2 +3e0\n");
  ASSERT_EQ(m.positions.rows(), 4);
  EXPECT_EQ(m.positions.row(0), Eigen::RowVector3d(1, 2, 3));
  EXPECT_EQ(m.positions.row(1), Eigen::RowVector3d(4, 5, 6));
  EXPECT_EQ(m.positions.row(2), Eigen::RowVector3d(7, 8, 9));
  EXPECT_EQ(m.positions.row(3), Eigen::RowVector3d(1, -2, 3));
  EXPECT_EQ(m.uvs.row(0), Eigen::RowVector2d(0.25, 0));  // vt u: v defaults to 0
  EXPECT_EQ(m.uvs.row(1), Eigen::RowVector2d(0.5, 0.75));
}

TEST(ObjIo, VertexOrderAndUvIndicesAreKept) {
  // UV i is not vertex i: both numberings survive, corner for corner.
  const ObjMesh m = parse_ok(
      "v 9 9 9\nv 0 0 0\nv 5 5 5\nv 1 1 1\n"
      "vt 0.4 0\nvt 0.3 0\nvt 0.2 0\nvt 0.1 0\n"
      "f 4/1 2/2 3/3\nf 1/4 4/1 3/3\n");
  EXPECT_EQ(m.positions.col(0).transpose(), Eigen::RowVector4d(9, 0, 5, 1));
  EXPECT_EQ(m.triangles, tri({{3, 1, 2}, {0, 3, 2}}));
  EXPECT_EQ(m.uv_triangles, tri({{0, 1, 2}, {3, 0, 2}}));
}

struct Malformed {
  const char* what;
  std::string text;
  ErrorKind kind;
  std::string field;  // expected Error::field()
};

TEST(ObjIo, MalformedLinesNameTheLineAndTheField) {
  const std::string v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const Malformed cases[] = {
      {"truncated face", v3 + "f 1 2\n", ErrorKind::kParse, "line 4: f"},
      {"index 0", v3 + "f 1 0 2\n", ErrorKind::kInvalid, "line 4: f[1].v"},
      {"index out of range", v3 + "f 1 2 4\n", ErrorKind::kInvalid, "line 4: f[2].v"},
      {"relative index before the first vertex", v3 + "f -1 -2 -4\n", ErrorKind::kInvalid, "line 4: f[2].v"},
      {"uv index out of range", v3 + "vt 0 0\nf 1/1 2/2 3/1\n", ErrorKind::kInvalid, "line 5: f[1].vt"},
      {"normal index 0", v3 + "vn 0 0 1\nf 1//1 2//0 3//1\n", ErrorKind::kInvalid, "line 5: f[1].vn"},
      {"NaN", "v 0 0 0\nv 1 nan 0\n", ErrorKind::kInvalid, "line 2: v.y"},
      {"infinity", "v 0 0 inf\n", ErrorKind::kInvalid, "line 1: v.z"},
      {"overflow", "v 0 0 1e999\n", ErrorKind::kInvalid, "line 1: v.z"},
      {"NaN uv", v3 + "vt 0.5 -nan\n", ErrorKind::kInvalid, "line 4: vt.v"},
      {"text garbage", v3 + "hello world\n", ErrorKind::kParse, "line 4: statement"},
      {"binary garbage", v3 + std::string("\x01\x02\x03 1 2\n"), ErrorKind::kParse, "line 4: statement"},
      {"non-numeric coordinate", "v 1 2 x\n", ErrorKind::kParse, "line 1: v.z"},
      {"trailing junk on a number", "v 1 2 3.0abc\n", ErrorKind::kParse, "line 1: v.z"},
      {"too few coordinates", "v 1 2\n", ErrorKind::kParse, "line 1: v"},
      {"five numbers", "v 1 2 3 4 5\n", ErrorKind::kParse, "line 1: v"},
      {"vn with two numbers", "v 0 0 0\nvn 0 1\n", ErrorKind::kParse, "line 2: vn"},
      {"empty vt", "v 0 0 0\nvt\n", ErrorKind::kParse, "line 2: vt"},
      {"bad corner", v3 + "f 1/ 2/ 3/\n", ErrorKind::kParse, "line 4: f[0]"},
      {"four-part corner", v3 + "f 1/1/1/1 2 3\n", ErrorKind::kParse, "line 4: f[0]"},
      {"non-numeric index", v3 + "f 1 two 3\n", ErrorKind::kParse, "line 4: f[1].v"},
      {"mixed forms in a face", v3 + "vt 0 0\nf 1/1 2 3/1\n", ErrorKind::kParse, "line 5: f[1]"},
      {"mixed forms across faces", v3 + "vt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n", ErrorKind::kInvalid, "line 6: f"},
      {"line element", v3 + "l 1 2\n", ErrorKind::kUnsupported, "line 4: l"},
      {"no vertices", "# nothing\nvt 0 0\n", ErrorKind::kInvalid, "v"},
      {"empty file", "", ErrorKind::kInvalid, "v"},
  };
  for (const Malformed& c : cases) {
    SCOPED_TRACE(c.what);
    const Error e = parse_error(c.text);
    EXPECT_EQ(e.kind(), c.kind) << e.message();
    EXPECT_EQ(e.field(), c.field) << e.message();
    EXPECT_EQ(e.source(), "test.obj");
    EXPECT_FALSE(e.what().empty());
  }
}

TEST(ObjIo, ErrorMessagesSayWhatWasExpected) {
  const Error zero = parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 0 2\n");
  EXPECT_EQ(zero.message(), "test.obj: line 4: f[1].v: index 0 is invalid (OBJ indices start at 1, or count back from -1)");
  const Error range = parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  EXPECT_NE(range.what().find("index 7"), std::string::npos) << range.message();
  EXPECT_NE(range.what().find("3 v lines"), std::string::npos) << range.message();
  const Error garbage = parse_error("v 0 0 0\nwat 1 2\n");
  EXPECT_NE(garbage.what().find("\"wat\""), std::string::npos) << garbage.message();
}

TEST(ObjIo, LimitsAreCheckedBeforeAllocating) {
  ObjReadOptions small;
  small.max_vertices = 2;
  Error e = parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n", small);
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  EXPECT_EQ(e.field(), "line 3: v");
  small = {};
  small.max_triangles = 1;
  e = parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\n", small);  // a quad is 2 triangles
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);
  small = {};
  small.max_bytes = 10;
  e = parse_error("v 0 0 0\nv 1 0 0\n", small);
  EXPECT_EQ(e.kind(), ErrorKind::kTooLarge);

  testing::ScratchDir dir;
  ASSERT_TRUE(schema::write_file_atomic(dir / "big.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  small = {};
  small.max_bytes = 8;
  auto r = read_obj(dir / "big.obj", small);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kTooLarge);
  auto missing = read_obj(dir / "missing.obj");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
}

TEST(ObjIo, WriterRefusesWhatTheReaderWould) {
  ObjMesh m = awkward_mesh();
  m.triangles(1, 2) = 4;
  auto r = format_obj(m);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "triangles[1][2]");
  m = awkward_mesh();
  m.uvs(0, 1) = std::nan("");
  EXPECT_FALSE(format_obj(m));
  m = awkward_mesh();
  m.uv_triangles.conservativeResize(1, 3);
  EXPECT_FALSE(format_obj(m));
  EXPECT_FALSE(format_obj(ObjMesh{}));
}

// ---- load_obj_template ----

ObjMesh square(double z) {
  ObjMesh m;
  m.positions.resize(4, 3);
  m.positions << -1, -1, 0, 1, -1, 0, 1, 1, z, -1, 1, z;
  m.uvs.resize(4, 2);
  m.uvs << 0, 0, 1, 0, 1, 1, 0, 1;
  m.triangles = tri({{0, 1, 2}, {0, 2, 3}});
  m.uv_triangles = tri({{3, 2, 1}, {3, 1, 0}});
  return m;
}

TEST(ObjTemplate, MorphsAreBlendshapeMinusNeutral) {
  testing::ScratchDir dir;
  const ObjMesh neutral = square(0), raised = square(0.3);
  ObjMesh shifted = square(0);
  shifted.positions.col(0).array() += 0.1;
  ASSERT_TRUE(write_obj(dir / "neutral face.obj", neutral));
  ASSERT_TRUE(write_obj(dir / "raised.obj", raised));
  ASSERT_TRUE(write_obj(dir / "shifted.obj", shifted));
  auto t = load_obj_template(dir / "neutral face.obj", {{"shifted", dir / "shifted.obj"}, {"raise", dir / "raised.obj"}});
  ASSERT_TRUE(t) << t.error().message();
  EXPECT_TRUE(validate(*t));
  EXPECT_EQ(t->neutral, neutral.positions);
  EXPECT_EQ(t->triangles, neutral.triangles);
  EXPECT_EQ(t->uvs, neutral.uvs);
  EXPECT_EQ(t->uv_triangles, neutral.uv_triangles);
  ASSERT_EQ(t->morphs.size(), 2u);  // no manifest: name order
  EXPECT_EQ(t->morphs[0].name, "raise");
  EXPECT_EQ(t->morphs[0].deltas, raised.positions - neutral.positions);
  EXPECT_EQ(t->morphs[1].name, "shifted");
  EXPECT_EQ(t->morphs[1].deltas, shifted.positions - neutral.positions);
  // The derived manifest.
  EXPECT_EQ(t->manifest.id, "neutral_face");
  EXPECT_EQ(t->manifest.mesh_file, "neutral face.obj");
  EXPECT_EQ(t->manifest.vertex_count, 4);
  EXPECT_EQ(t->manifest.units, "m");
  EXPECT_EQ(t->manifest.groups.at("face"), (std::vector<int>{0, 1, 2, 3}));
  ASSERT_EQ(t->manifest.blendshapes.size(), 2u);
  EXPECT_EQ(t->manifest.blendshapes[0].name, "raise");
  EXPECT_EQ(t->manifest.blendshapes[0].group, schema::BlendshapeGroup::kExpression);
  EXPECT_EQ(t->manifest.blendshapes[0].region, std::vector<std::string>{"face"});
  auto shape = evaluate_shape(*t, {{"raise", 1.0}});
  ASSERT_TRUE(shape);
  EXPECT_EQ(*shape, raised.positions);
}

TEST(ObjTemplate, WithAManifestMorphsFollowItsOrder) {
  testing::ScratchDir dir;
  ASSERT_TRUE(write_obj(dir / "n.obj", square(0)));
  ASSERT_TRUE(write_obj(dir / "a.obj", square(0.1)));
  ASSERT_TRUE(write_obj(dir / "b.obj", square(0.2)));
  schema::TemplateManifest m;
  m.id = "square";
  m.mesh_file = "n.obj";
  m.vertex_count = 4;
  m.groups["face"] = {0, 1, 2, 3};
  m.blendshapes = {{"zeta", schema::BlendshapeGroup::kExpression, {"face"}, {}}, {"alpha", schema::BlendshapeGroup::kExpression, {"face"}, {}}};
  auto t = load_obj_template(dir / "n.obj", {{"alpha", dir / "a.obj"}, {"zeta", dir / "b.obj"}}, m);
  ASSERT_TRUE(t) << t.error().message();
  ASSERT_EQ(t->morphs.size(), 2u);
  EXPECT_EQ(t->morphs[0].name, "zeta");
  EXPECT_EQ(t->morphs[1].name, "alpha");
  EXPECT_EQ(t->manifest, m);

  // A manifest shape without a file, and a manifest of another vertex count.
  auto missing = load_obj_template(dir / "n.obj", {{"alpha", dir / "a.obj"}}, m);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("zeta"), std::string::npos) << missing.error().message();
  m.vertex_count = 5;
  auto wrong = load_obj_template(dir / "n.obj", {{"alpha", dir / "a.obj"}, {"zeta", dir / "b.obj"}}, m);
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().field(), "mesh.vertex_count");
}

TEST(ObjTemplate, RefusesShapesWithOtherVerticesOrFacesNamingTheFile) {
  testing::ScratchDir dir;
  ASSERT_TRUE(write_obj(dir / "n.obj", square(0)));
  ObjMesh five = square(0);
  five.positions.conservativeResize(5, 3);
  five.positions.row(4) << 0, 0, 0;
  ASSERT_TRUE(write_obj(dir / "five.obj", five));
  ObjMesh flipped = square(0);
  flipped.triangles = tri({{0, 2, 1}, {0, 3, 2}});
  ASSERT_TRUE(write_obj(dir / "flipped.obj", flipped));
  ObjMesh fewer = square(0);
  fewer.triangles.conservativeResize(1, 3);
  fewer.uv_triangles.conservativeResize(1, 3);
  ASSERT_TRUE(write_obj(dir / "fewer.obj", fewer));

  auto a = load_obj_template(dir / "n.obj", {{"five", dir / "five.obj"}});
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().source(), (dir / "five.obj").string());
  EXPECT_EQ(a.error().field(), "v");
  EXPECT_NE(a.error().what().find("5 vertices"), std::string::npos) << a.error().message();
  auto b = load_obj_template(dir / "n.obj", {{"flipped", dir / "flipped.obj"}});
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().source(), (dir / "flipped.obj").string());
  EXPECT_EQ(b.error().field(), "f");
  auto c = load_obj_template(dir / "n.obj", {{"fewer", dir / "fewer.obj"}});
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().field(), "f");
  auto d = load_obj_template(dir / "n.obj", {{"gone", dir / "gone.obj"}});
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().kind(), ErrorKind::kIo);
}

}  // namespace
}  // namespace avateer::face
