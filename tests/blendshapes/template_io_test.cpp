// Template I/O (template_io.h) on small templates built here: save_template -> load_template gives
// exactly saved_form (float32 rounding, per-vertex UVs), derived manifests for meshes without one,
// glTF primitives merged in order, mesh selection, and clear errors for what does not fit.
#include <gtest/gtest.h>

#include <cmath>

#include "avateer/blendshapes/obj_io.h"
#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/names.h"
#include "avateer/gltf_io/io.h"
#include "testing.h"

namespace avateer::face {
namespace {

// A 3 x 3 grid, symmetric about x = 0 (triangulation mirrored too), bulging toward +Z; vertex
// i = 3 * row + column, x = 0.7 * (column - 1), y = 0.6 * (row - 1): 0.7 and 0.6 are not floats.
// UVs are numbered in reverse (uv k belongs to vertex 8 - k), as an OBJ may number them.
FaceTemplate grid_template() {
  FaceTemplate t;
  t.neutral.resize(9, 3);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.neutral.row(3 * r + c) << 0.7 * (c - 1), 0.6 * (r - 1), 0.5 - 0.1 * (c - 1) * (c - 1);
  }
  t.triangles.resize(8, 3);
  int f = 0;
  for (int r = 0; r < 2; ++r) {
    const int a = 3 * r, b = a + 1, d = a + 3, e = a + 4;  // left cell: diagonal a-e
    t.triangles.row(f++) << a, b, e;
    t.triangles.row(f++) << a, e, d;
    const int a2 = a + 1, b2 = a + 2, d2 = a + 4, e2 = a + 5;  // right cell: diagonal b2-d2 (the mirror)
    t.triangles.row(f++) << a2, b2, d2;
    t.triangles.row(f++) << b2, e2, d2;
  }
  t.uvs.resize(9, 2);
  for (int i = 0; i < 9; ++i) {
    const int k = 8 - i;
    t.uvs.row(k) << (t.neutral(i, 0) + 0.7) / 1.4, (t.neutral(i, 1) + 0.6) / 1.2 * 0.9 + 0.05;
  }
  t.uv_triangles = (Eigen::MatrixX3i::Constant(8, 3, 8) - t.triangles).eval();
  Eigen::MatrixX3d jaw = Eigen::MatrixX3d::Zero(9, 3);
  jaw.block(0, 1, 3, 1).setConstant(-0.3);
  Eigen::MatrixX3d left = Eigen::MatrixX3d::Zero(9, 3), right = Eigen::MatrixX3d::Zero(9, 3);
  left.row(2) << 0.05, 0.1, 1.0 / 3.0;  // +X: the face's own left
  right.row(0) << -0.05, 0.1, 1.0 / 3.0;
  t.morphs = {{"AU26", jaw}, {"AU12_L", left}, {"AU12_R", right}};
  schema::TemplateManifest& m = t.manifest;
  m.id = "grid";
  m.mesh_file = "grid.obj";
  m.vertex_count = 9;
  m.units = "cm";
  m.groups["face"] = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  m.groups["mouth"] = {0, 1, 2};
  m.symmetry = {2, 1, 0, 5, 4, 3, 8, 7, 6};
  m.chin_anchor = 1;
  m.blendshapes = {{"AU26", schema::BlendshapeGroup::kExpression, {"mouth"}, {}},
                   {"AU12_L", schema::BlendshapeGroup::kExpression, {"mouth"}, {}},
                   {"AU12_R", schema::BlendshapeGroup::kExpression, {"mouth"}, {}},
                   {"SMILE", schema::BlendshapeGroup::kFap, {"mouth"}, {{"AU12_L", 0.5}, {"AU12_R", 0.5}}}};
  return t;
}

ObjMesh obj_of(const FaceTemplate& t) {
  ObjMesh m;
  m.positions = t.neutral;
  m.triangles = t.triangles;
  m.uvs = t.uvs;
  m.uv_triangles = t.uv_triangles;
  return m;
}

FaceTemplate load_ok(const std::filesystem::path& p, const LoadOptions& o = {}) {
  auto t = load_template(p, o);
  EXPECT_TRUE(t) << t.error().message();
  return t ? *t : FaceTemplate{};
}

TEST(TemplateIo, GridTemplateIsValid) { EXPECT_TRUE(validate(grid_template())); }

TEST(TemplateIo, SaveThenLoadGivesExactlyTheSavedForm) {
  testing::ScratchDir dir;
  const FaceTemplate t = grid_template();
  const auto glb = dir / "grid.glb";
  ASSERT_TRUE(save_template(t, glb));
  EXPECT_TRUE(std::filesystem::exists(dir / "grid.manifest.json"));
  auto expected = saved_form(t, glb);
  ASSERT_TRUE(expected) << expected.error().message();
  // From the GLB (its manifest found beside it) and from the manifest: the same template.
  const FaceTemplate from_glb = load_ok(glb);
  const FaceTemplate from_manifest = load_ok(dir / "grid.manifest.json");
  EXPECT_TRUE(from_glb == *expected);
  EXPECT_TRUE(from_manifest == *expected);

  // What saved_form is, spelled out independently of the implementation.
  const FaceTemplate& s = *expected;
  EXPECT_EQ(s.neutral, t.neutral.cast<float>().cast<double>());
  ASSERT_EQ(s.morphs.size(), t.morphs.size());
  for (std::size_t k = 0; k < t.morphs.size(); ++k) {
    EXPECT_EQ(s.morphs[k].name, t.morphs[k].name);
    EXPECT_EQ(s.morphs[k].deltas, t.morphs[k].deltas.cast<float>().cast<double>()) << k;
  }
  EXPECT_EQ(s.triangles, t.triangles);
  EXPECT_EQ(s.uv_triangles, t.triangles);  // one UV per vertex now
  ASSERT_EQ(s.uvs.rows(), 9);
  for (int i = 0; i < 9; ++i) {
    const Eigen::RowVector2d uv = t.uvs.row(8 - i);
    EXPECT_EQ(s.uvs(i, 0), double(float(uv(0)))) << i;
    EXPECT_EQ(s.uvs(i, 1), 1.0 - double(float(1.0 - uv(1)))) << i;
    EXPECT_NEAR(s.uvs(i, 1), uv(1), 1e-7) << i;  // v up, as it was
  }
  schema::TemplateManifest m = t.manifest;
  m.mesh_file = "grid.glb";
  EXPECT_EQ(s.manifest, m);
  // 0.7 is not a float: the round trip is not the identity on this template...
  EXPECT_FALSE(s == t);
  EXPECT_LT((s.neutral - t.neutral).cwiseAbs().maxCoeff(), 1e-7);
  // ...but it is on anything saved once: saved_form is idempotent, and a loaded template
  // saved again loads back bit for bit.
  auto twice = saved_form(s, glb);
  ASSERT_TRUE(twice);
  EXPECT_TRUE(*twice == s);
  ASSERT_TRUE(save_template(from_glb, dir / "again.glb"));
  FaceTemplate again = load_ok(dir / "again.glb");
  again.manifest.mesh_file = "grid.glb";
  EXPECT_TRUE(again == from_glb);
}

TEST(TemplateIo, FloatExactPerVertexTemplateRoundTripsUnchanged) {
  testing::ScratchDir dir;
  FaceTemplate t = grid_template();
  t.neutral = t.neutral.cast<float>().cast<double>();
  for (Morph& m : t.morphs) m.deltas = m.deltas.cast<float>().cast<double>();
  Eigen::MatrixX2d per_vertex(9, 2);
  for (int i = 0; i < 9; ++i) per_vertex.row(i) << 0.125 * i, 1.0 - 0.0625 * i;
  t.uvs = per_vertex;
  t.uv_triangles = t.triangles;
  t.manifest.mesh_file = "exact.glb";
  ASSERT_TRUE(save_template(t, dir / "exact.glb"));
  EXPECT_TRUE(load_ok(dir / "exact.glb") == t);
}

TEST(TemplateIo, WithoutSymmetryLoadComputesIt) {
  testing::ScratchDir dir;
  FaceTemplate t = grid_template();
  const auto symmetry = t.manifest.symmetry;
  t.manifest.symmetry.clear();
  ASSERT_TRUE(save_template(t, dir / "grid.glb"));
  LoadOptions keep;
  keep.derive_symmetry = false;
  auto expected = saved_form(t, dir / "grid.glb");
  ASSERT_TRUE(expected);
  EXPECT_TRUE(load_ok(dir / "grid.glb", keep) == *expected);
  const FaceTemplate computed = load_ok(dir / "grid.glb");
  EXPECT_EQ(computed.manifest.symmetry, symmetry);
}

TEST(TemplateIo, SaveRefusesWhatAGlbCannotHold) {
  testing::ScratchDir dir;
  FaceTemplate seam = grid_template();
  seam.uvs.conservativeResize(10, 2);
  seam.uvs.row(9) << 0.9, 0.9;
  seam.uv_triangles(0, 0) = 9;  // vertex 0 gets a second texture coordinate
  Status s = save_template(seam, dir / "seam.glb");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(s.error().field(), "uvs");
  EXPECT_NE(s.error().what().find("seam"), std::string::npos) << s.error().message();
  EXPECT_FALSE(std::filesystem::exists(dir / "seam.glb"));
  EXPECT_FALSE(saved_form(seam, dir / "seam.glb"));

  FaceTemplate huge = grid_template();
  huge.neutral(4, 2) = 1e300;
  s = save_template(huge, dir / "huge.glb");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "neutral[4][2]");

  FaceTemplate no_faces = grid_template();
  no_faces.triangles.resize(0, 3);
  no_faces.uv_triangles.resize(0, 3);
  no_faces.uvs.resize(0, 2);
  s = save_template(no_faces, dir / "points.glb");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "triangles");

  FaceTemplate broken = grid_template();
  broken.morphs.pop_back();  // AU12_R is in the manifest but has no morph target
  EXPECT_FALSE(save_template(broken, dir / "broken.glb"));

  s = save_template(grid_template(), dir / "grid.gltf");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
}

TEST(TemplateIo, ObjWithoutManifestGetsADerivedOne) {
  testing::ScratchDir dir;
  const FaceTemplate t = grid_template();
  const auto path = dir / "my face (v2).obj";
  ASSERT_TRUE(write_obj(path, obj_of(t)));
  LoadOptions plain;
  plain.derive_symmetry = false;
  const FaceTemplate a = load_ok(path, plain);
  EXPECT_EQ(a.neutral, t.neutral);
  EXPECT_EQ(a.triangles, t.triangles);
  EXPECT_EQ(a.uvs, t.uvs);
  EXPECT_EQ(a.uv_triangles, t.uv_triangles);
  EXPECT_TRUE(a.morphs.empty());
  const schema::TemplateManifest& m = a.manifest;
  EXPECT_EQ(m.id, "my_face__v2_");
  EXPECT_EQ(m.mesh_file, "my face (v2).obj");
  EXPECT_EQ(m.vertex_count, 9);
  EXPECT_EQ(m.units, "m");
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_EQ(m.groups.at("face"), t.manifest.groups.at("face"));
  EXPECT_TRUE(m.symmetry.empty());
  EXPECT_TRUE(m.ibug68.empty());
  EXPECT_FALSE(m.chin_anchor.has_value());
  EXPECT_TRUE(m.blendshapes.empty());
  // By default the symmetry is computed at load: the grid's mirror is column c <-> 2 - c.
  const FaceTemplate b = load_ok(path);
  EXPECT_EQ(b.manifest.symmetry, t.manifest.symmetry);
}

TEST(TemplateIo, ManifestWhoseVertexCountDiffersIsAClearError) {
  testing::ScratchDir dir;
  FaceTemplate t = grid_template();
  ASSERT_TRUE(write_obj(dir / "grid.obj", obj_of(t)));
  t.manifest.vertex_count = 10;
  t.manifest.symmetry.clear();
  ASSERT_TRUE(schema::write_template_manifest(dir / "grid.manifest.json", t.manifest));
  for (const auto& p : {dir / "grid.manifest.json", dir / "grid.obj"}) {
    auto r = load_template(p);
    ASSERT_FALSE(r) << p;
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(r.error().source(), (dir / "grid.manifest.json").string());
    EXPECT_EQ(r.error().field(), "mesh.vertex_count");
    EXPECT_NE(r.error().what().find("says 10"), std::string::npos) << r.error().message();
    EXPECT_NE(r.error().what().find("has 9"), std::string::npos) << r.error().message();
  }
}

TEST(TemplateIo, ManifestBlendshapeWithoutMorphTargetIsRefused) {
  testing::ScratchDir dir;
  const FaceTemplate t = grid_template();               // its manifest lists AU26, AU12_L, AU12_R
  ASSERT_TRUE(write_obj(dir / "grid.obj", obj_of(t)));  // an OBJ has no morph targets
  ASSERT_TRUE(schema::write_template_manifest(dir / "grid.manifest.json", t.manifest));
  auto r = load_template(dir / "grid.manifest.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("AU26"), std::string::npos) << r.error().message();
}

TEST(TemplateIo, MeshOverrideReadsAnotherMeshWithTheManifest) {
  testing::ScratchDir dir;
  std::filesystem::create_directories(dir / "repo");
  std::filesystem::create_directories(dir / "data");
  FaceTemplate t = grid_template();
  t.morphs.clear();
  t.manifest.blendshapes.clear();
  t.manifest.mesh_file = "not_here.obj";
  ASSERT_TRUE(schema::write_template_manifest(dir / "repo" / "grid.manifest.json", t.manifest));
  ASSERT_TRUE(write_obj(dir / "data" / "grid.obj", obj_of(t)));
  auto missing = load_template(dir / "repo" / "grid.manifest.json");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  LoadOptions o;
  o.mesh = dir / "data" / "grid.obj";
  const FaceTemplate loaded = load_ok(dir / "repo" / "grid.manifest.json", o);
  EXPECT_TRUE(loaded == t);  // the manifest as read, mesh.file included
  auto misuse = load_template(dir / "data" / "grid.obj", o);
  ASSERT_FALSE(misuse);
  EXPECT_EQ(misuse.error().field(), "options.mesh");
}

TEST(TemplateIo, UnknownMeshKindIsUnsupported) {
  testing::ScratchDir dir;
  ASSERT_TRUE(schema::write_file_atomic(dir / "face.ply", "ply\n"));
  auto r = load_template(dir / "face.ply");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kUnsupported);
}

TEST(TemplateIo, SanitizeId) {
  EXPECT_EQ(sanitize_id("canonical_face_model"), "canonical_face_model");
  EXPECT_EQ(sanitize_id("Robot Expressive!"), "Robot_Expressive_");
  EXPECT_EQ(sanitize_id(".hidden"), "_hidden");
  EXPECT_EQ(sanitize_id("-x.v2"), "_x.v2");
  EXPECT_EQ(sanitize_id(""), "template");
  EXPECT_EQ(sanitize_id(std::string(100, 'a')), std::string(64, 'a'));
  EXPECT_TRUE(schema::is_valid_id(sanitize_id("\xc3\xa9t\xc3\xa9")));
}

// ---- glTF ----

// A primitive of n vertices in a fan, with K morph targets and optionally TEXCOORD_0.
gltf::Primitive fan_primitive(int n, float x0, int targets, bool uv, float target_scale) {
  gltf::Primitive p;
  p.positions.resize(n, 3);
  for (int i = 0; i < n; ++i) p.positions.row(i) << x0 + 0.125f * float(i), 0.1f * float(i % 2), 0.3f;
  for (int i = 1; i + 1 < n; ++i) p.indices.insert(p.indices.end(), {0u, std::uint32_t(i), std::uint32_t(i + 1)});
  if (uv) {
    gltf::Vectors2 t(n, 2);
    for (int i = 0; i < n; ++i) t.row(i) << 0.1f * float(i), 0.3f + 0.05f * float(i);  // v down, as glTF stores it
    p.uv0 = t;
  }
  for (int k = 0; k < targets; ++k) {
    gltf::MorphTarget m;
    m.position_deltas = gltf::Vectors3::Constant(n, 3, target_scale * float(k + 1));
    p.targets.push_back(m);
  }
  return p;
}

gltf::Document one_mesh_document(std::vector<gltf::Primitive> primitives, std::vector<std::string> names) {
  gltf::Document d;
  gltf::Mesh mesh;
  mesh.name = "face";
  mesh.weights.assign(primitives[0].targets.size(), 0.0f);
  mesh.target_names = std::move(names);
  mesh.primitives = std::move(primitives);
  d.meshes.push_back(mesh);
  gltf::Node node;
  node.name = "Face";
  node.mesh = 0;
  node.translation = Eigen::Vector3f(1, 2, 3);  // placement in a scene: not applied to a template
  node.scale = Eigen::Vector3f(100, 100, 100);
  d.nodes.push_back(node);
  d.scenes.push_back({"scene", {0}});
  d.scene = 0;
  return d;
}

TEST(TemplateIoGltf, PrimitivesMergeInOrderWithUnnamedTargetsAndFlippedUvs) {
  testing::ScratchDir dir;
  const gltf::Document d = one_mesh_document({fan_primitive(4, 0, 2, true, 0.01f), fan_primitive(5, -1, 2, true, 0.02f)}, {});
  ASSERT_TRUE(gltf::write_glb(dir / "two parts.glb", d));
  const FaceTemplate t = load_ok(dir / "two parts.glb");
  const gltf::Primitive& p0 = d.meshes[0].primitives[0];
  const gltf::Primitive& p1 = d.meshes[0].primitives[1];
  ASSERT_EQ(t.vertex_count(), 9);
  EXPECT_EQ(t.neutral.topRows(4), p0.positions.cast<double>());  // the mesh's own coordinates
  EXPECT_EQ(t.neutral.bottomRows(5), p1.positions.cast<double>());
  ASSERT_EQ(t.triangles.rows(), 2 + 3);
  EXPECT_EQ(t.triangles.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(t.triangles.row(2), Eigen::RowVector3i(4, 5, 6));  // shifted by primitive 0's 4 vertices
  EXPECT_EQ(t.triangles.row(4), Eigen::RowVector3i(4, 7, 8));
  EXPECT_EQ(t.uv_triangles, t.triangles);
  for (int i = 0; i < 9; ++i) {
    const gltf::Vectors2& uv = i < 4 ? *p0.uv0 : *p1.uv0;
    const int j = i < 4 ? i : i - 4;
    EXPECT_EQ(t.uvs(i, 0), double(uv(j, 0)));
    EXPECT_EQ(t.uvs(i, 1), 1.0 - double(uv(j, 1))) << "v up in the template, down in glTF";
  }
  ASSERT_EQ(t.morphs.size(), 2u);
  EXPECT_EQ(t.morphs[0].name, "target0");
  EXPECT_EQ(t.morphs[1].name, "target1");
  EXPECT_EQ(t.morphs[1].deltas(0, 0), double(0.02f));
  EXPECT_EQ(t.morphs[1].deltas(8, 2), double(0.04f));
  EXPECT_EQ(t.manifest.id, "two_parts");
  EXPECT_EQ(t.manifest.mesh_file, "two parts.glb");
  ASSERT_EQ(t.manifest.blendshapes.size(), 2u);
  EXPECT_EQ(t.manifest.blendshapes[1].name, "target1");
  EXPECT_EQ(t.manifest.blendshapes[1].group, schema::BlendshapeGroup::kExpression);
  EXPECT_EQ(t.manifest.blendshapes[1].region, std::vector<std::string>{"face"});
  EXPECT_EQ(t.manifest.groups.at("face").size(), 9u);
  EXPECT_EQ(t.manifest.symmetry.size(), 9u);  // computed at load (LoadOptions::derive_symmetry)
}

TEST(TemplateIoGltf, UvsOnlyWhenEveryPrimitiveHasThem) {
  testing::ScratchDir dir;
  ASSERT_TRUE(gltf::write_glb(dir / "mixed.glb", one_mesh_document({fan_primitive(4, 0, 0, true, 0), fan_primitive(3, 1, 0, false, 0)}, {})));
  const FaceTemplate t = load_ok(dir / "mixed.glb");
  EXPECT_EQ(t.vertex_count(), 7);
  EXPECT_EQ(t.uvs.rows(), 0);
  EXPECT_EQ(t.uv_triangles.rows(), 0);
}

TEST(TemplateIoGltf, MorphNamesAreMadeBlendshapeNames) {
  testing::ScratchDir dir;
  ASSERT_TRUE(gltf::write_glb(dir / "keys.glb", one_mesh_document({fan_primitive(4, 0, 3, false, 0.01f)}, {"Key 1", "Key 1", "3d"})));
  const FaceTemplate t = load_ok(dir / "keys.glb");
  ASSERT_EQ(t.morphs.size(), 3u);
  EXPECT_EQ(t.morphs[0].name, "Key_1");
  EXPECT_EQ(t.morphs[1].name, "Key_1_2");
  EXPECT_EQ(t.morphs[2].name, "shape_3d");
  EXPECT_EQ(t.manifest.blendshapes[2].name, "shape_3d");
  ASSERT_TRUE(gltf::write_glb(dir / "half.glb", one_mesh_document({fan_primitive(4, 0, 1, false, 0.01f)}, {"smile_L"})));
  auto half = load_template(dir / "half.glb");
  ASSERT_FALSE(half);
  EXPECT_EQ(half.error().field(), "morphs[0]");
  EXPECT_EQ(half.error().source(), (dir / "half.glb").string());
  EXPECT_NE(half.error().what().find("smile_R"), std::string::npos) << half.error().message();
}

// Three meshes: no targets (node Body), targets that move nothing (HeadA), moving targets (HeadB).
gltf::Document three_meshes() {
  gltf::Document d;
  const char* names[] = {"body", "head_a", "head_b"};
  const char* nodes[] = {"Body", "HeadA", "HeadB"};
  for (int m = 0; m < 3; ++m) {
    gltf::Mesh mesh;
    mesh.name = names[m];
    mesh.primitives.push_back(fan_primitive(3 + m, 0, m == 0 ? 0 : 1, false, m == 2 ? 0.01f : 0.0f));
    mesh.weights.assign(mesh.primitives[0].targets.size(), 0.0f);
    if (m > 0) mesh.target_names = {"Angry"};
    d.meshes.push_back(mesh);
    gltf::Node node;
    node.name = nodes[m];
    node.mesh = static_cast<std::size_t>(m);
    d.nodes.push_back(node);
  }
  d.scenes.push_back({"scene", {0, 1, 2}});
  d.scene = 0;
  return d;
}

TEST(TemplateIoGltf, ChoosingTheMesh) {
  testing::ScratchDir dir;
  ASSERT_TRUE(gltf::write_glb(dir / "avatar.glb", three_meshes()));
  const auto path = dir / "avatar.glb";
  EXPECT_EQ(load_ok(path).vertex_count(), 5);  // default: the first mesh whose targets move something
  LoadOptions o;
  o.node_name = "HeadA";
  EXPECT_EQ(load_ok(path, o).vertex_count(), 4);
  o = {};
  o.mesh_name = "head_b";
  EXPECT_EQ(load_ok(path, o).vertex_count(), 5);
  o = {};
  o.mesh_index = 0;
  const FaceTemplate body = load_ok(path, o);
  EXPECT_EQ(body.vertex_count(), 3);
  EXPECT_TRUE(body.morphs.empty());

  o = {};
  o.node_name = "Nope";
  auto r = load_template(path, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "options.node_name");
  EXPECT_NE(r.error().what().find("[2] \"head_b\" on node \"HeadB\" (5 vertices, 1 morph targets)"), std::string::npos) << r.error().message();
  o = {};
  o.mesh_index = 3;
  EXPECT_FALSE(load_template(path, o));
  o = {};
  o.mesh_name = "head_b";
  o.mesh_index = 1;
  r = load_template(path, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "options");

  gltf::Document no_targets = three_meshes();
  no_targets.meshes.pop_back();
  no_targets.nodes.pop_back();
  no_targets.scenes[0].nodes.pop_back();
  no_targets.meshes[1].primitives[0].targets.clear();
  no_targets.meshes[1].weights.clear();
  no_targets.meshes[1].target_names.clear();
  ASSERT_TRUE(gltf::write_glb(dir / "plain.glb", no_targets));
  r = load_template(dir / "plain.glb");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "meshes");
  EXPECT_NE(r.error().what().find("\"body\""), std::string::npos) << r.error().message();

  ASSERT_TRUE(write_obj(dir / "grid.obj", obj_of(grid_template())));
  o = {};
  o.node_name = "Face";
  EXPECT_FALSE(load_template(dir / "grid.obj", o));
}

}  // namespace
}  // namespace avateer::face
