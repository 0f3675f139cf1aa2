// Writing GLB and reading it back: everything the writer writes comes back equal.
#include <gtest/gtest.h>

#include <filesystem>

#include "avateer/data_schema/files.h"
#include "avateer/gltf_io/io.h"
#include "gltf_fixtures.h"
#include "testing.h"

namespace avateer::gltf {
namespace {

Document round_trip(const Document& doc) {
  auto bytes = encode_glb(doc);
  EXPECT_TRUE(bytes) << bytes.error().message();
  if (!bytes) return {};
  auto back = parse_gltf(*bytes, "memory.glb");
  EXPECT_TRUE(back) << back.error().message();
  return back ? *back : Document{};
}

TEST(GltfRoundTrip, FixtureIsValid) {
  const Document d = fixtures::skinned_quad();
  Status s = validate(d, "fixture");
  EXPECT_TRUE(s) << s.error().message();
}

TEST(GltfRoundTrip, SkinnedQuadComesBackEqual) {
  const Document d = fixtures::skinned_quad();
  const Document back = round_trip(d);
  EXPECT_EQ(first_difference(d, back), std::nullopt);
  EXPECT_TRUE(d == back);
  // The parts that matter spelled out, so that a broken operator== cannot hide them.
  ASSERT_EQ(back.meshes.size(), 1u);
  const Primitive& p = back.meshes[0].primitives[0];
  EXPECT_EQ(p.indices, fixtures::kQuadIndices);
  ASSERT_EQ(p.targets.size(), 2u);
  EXPECT_FLOAT_EQ(p.targets[0].position_deltas(2, 2), 0.1f);
  EXPECT_TRUE(p.targets[0].normal_deltas.has_value());
  EXPECT_FALSE(p.targets[1].normal_deltas.has_value());
  EXPECT_EQ(back.meshes[0].target_names, (std::vector<std::string>{"Smile", "Blink"}));
  ASSERT_EQ(back.skins.size(), 1u);
  EXPECT_EQ(back.skins[0].joints, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(back.nodes[2].parent, std::optional<std::size_t>(1));
  EXPECT_EQ(back.animations[0].samplers[2].interpolation, Interpolation::kCubicSpline);
}

TEST(GltfRoundTrip, EqualityNoticesEachKindOfChange) {
  const Document d = fixtures::skinned_quad();
  auto changed = [&](auto edit) {
    Document e = d;
    edit(e);
    return first_difference(d, e);
  };
  EXPECT_NE(changed([](Document& e) { e.meshes[0].primitives[0].targets[1].position_deltas(3, 1) = 0.0f; }), std::nullopt);
  EXPECT_NE(changed([](Document& e) { e.meshes[0].primitives[0].normals.reset(); }), std::nullopt);
  EXPECT_NE(changed([](Document& e) { e.meshes[0].target_names[0] = "Frown"; }), std::nullopt);
  EXPECT_NE(changed([](Document& e) { e.nodes[2].rotation.w() = 0.5f; }), std::nullopt);
  EXPECT_NE(changed([](Document& e) { e.skins[0].inverse_bind_matrices[1](0, 3) += 1.0f; }), std::nullopt);
  EXPECT_NE(changed([](Document& e) { e.animations[0].channels[0].path = AnimationPath::kScale; }), std::nullopt);
  EXPECT_NE(changed([](Document& e) { e.meshes[0].primitives[0].positions.conservativeResize(3, 3); }), std::nullopt);
  const auto diff = changed([](Document& e) { e.meshes[0].primitives[0].targets[1].position_deltas(3, 1) = 0.0f; });
  ASSERT_TRUE(diff.has_value());
  EXPECT_NE(diff->find("meshes[0].primitives[0].targets[1].position_deltas"), std::string::npos) << *diff;
}

TEST(GltfRoundTrip, TargetNamesAreWrittenToMeshExtras) {
  auto bytes = encode_glb(fixtures::skinned_quad());
  ASSERT_TRUE(bytes) << bytes.error().message();
  const auto j = fixtures::glb_json(*bytes);
  EXPECT_EQ(j["meshes"][0]["extras"]["targetNames"], nlohmann::json({"Smile", "Blink"}));
  EXPECT_EQ(j["meshes"][0]["weights"], nlohmann::json({0.0, 0.25}));
  EXPECT_EQ(j["asset"]["version"], "2.0");
  // A mesh without names gets no extras at all.
  Document d = fixtures::skinned_quad();
  d.meshes[0].target_names.clear();
  bytes = encode_glb(d);
  ASSERT_TRUE(bytes);
  EXPECT_FALSE(fixtures::glb_json(*bytes)["meshes"][0].contains("extras"));
  EXPECT_TRUE(round_trip(d) == d);
}

TEST(GltfRoundTrip, GlbLayoutIsAligned) {
  auto bytes = encode_glb(fixtures::skinned_quad());
  ASSERT_TRUE(bytes);
  ASSERT_GE(bytes->size(), 28u);
  EXPECT_EQ(bytes->substr(0, 4), "glTF");
  std::uint32_t length = 0;
  std::memcpy(&length, bytes->data() + 8, 4);
  EXPECT_EQ(length, bytes->size());
  EXPECT_EQ(bytes->size() % 4, 0u);
  const auto j = fixtures::glb_json(*bytes);
  for (const auto& v : j["bufferViews"]) EXPECT_EQ(v.value("byteOffset", 0) % 4, 0);
}

TEST(GltfRoundTrip, WriteGlbIsAtomicAndReadsBack) {
  testing::ScratchDir dir;
  const Document d = fixtures::skinned_quad();
  ASSERT_TRUE(write_glb(dir / "quad.glb", d));
  auto back = read_gltf(dir / "quad.glb");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(first_difference(d, *back), std::nullopt);
  // Only the target is left in the folder (no temporary file).
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  // A failed write leaves the previous file untouched.
  Document bad = d;
  bad.nodes[0].children.push_back(99);
  Status s = write_glb(dir / "quad.glb", bad);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(s.error().field(), "nodes[0].children[2]");
  auto still = read_gltf(dir / "quad.glb");
  ASSERT_TRUE(still);
  EXPECT_TRUE(*still == d);
}

TEST(GltfRoundTrip, LargeMeshUsesUnsignedIntIndices) {
  Document d;
  Mesh mesh;
  Primitive p;
  const int side = 300;  // 90000 vertices > 65535
  p.positions.resize(side * side, 3);
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) p.positions.row(y * side + x) << 0.01f * x, 0.01f * y, 0.0f;
  }
  for (int y = 0; y + 1 < side; ++y) {
    for (int x = 0; x + 1 < side; ++x) {
      const std::uint32_t a = y * side + x;
      p.indices.insert(p.indices.end(), {a, a + 1, a + side + 1, a, a + side + 1, a + side});
    }
  }
  mesh.primitives = {p};
  d.meshes = {mesh};
  d.nodes.resize(1);
  d.nodes[0].mesh = 0;
  auto bytes = encode_glb(d);
  ASSERT_TRUE(bytes) << bytes.error().message();
  const auto j = fixtures::glb_json(*bytes);
  const int indices = j["meshes"][0]["primitives"][0]["indices"];
  EXPECT_EQ(j["accessors"][indices]["componentType"], 5125);  // UNSIGNED_INT
  EXPECT_TRUE(round_trip(d) == d);
  // The fixture's small mesh uses UNSIGNED_SHORT.
  const auto small = fixtures::glb_json(encode_glb(fixtures::skinned_quad()).value());
  const int small_indices = small["meshes"][0]["primitives"][0]["indices"];
  EXPECT_EQ(small["accessors"][small_indices]["componentType"], 5123);
}

TEST(GltfRoundTrip, EmptyDocumentAndNodeOnlyDocument) {
  EXPECT_TRUE(round_trip(Document{}) == Document{});
  Document d;
  d.nodes.resize(2);
  d.nodes[0].name = "a";
  d.nodes[0].children = {1};
  d.nodes[1].scale = {2, 2, 2};
  d = link_parents(std::move(d));
  d.scenes = {Scene{"", {0}}};
  EXPECT_EQ(first_difference(round_trip(d), d), std::nullopt);
}

TEST(GltfRoundTrip, WriterRefusesWhatTheReaderWouldRefuse) {
  struct Case {
    const char* field;
    std::function<void(Document&)> edit;
  };
  const std::vector<Case> cases = {
      {"meshes[0].primitives[0].indices", [](Document& d) { d.meshes[0].primitives[0].indices[4] = 4; }},
      {"meshes[0].primitives[0].attributes.POSITION",
       [](Document& d) { d.meshes[0].primitives[0].positions(1, 1) = std::numeric_limits<float>::quiet_NaN(); }},
      {"meshes[0].primitives[0].targets[1].POSITION",
       [](Document& d) { d.meshes[0].primitives[0].targets[1].position_deltas.conservativeResize(3, 3); }},
      {"meshes[0].weights", [](Document& d) { d.meshes[0].weights.pop_back(); }},
      {"meshes[0].extras.targetNames", [](Document& d) { d.meshes[0].target_names.push_back("Extra"); }},
      {"meshes[0].primitives[0].attributes.JOINTS_0", [](Document& d) { (*d.meshes[0].primitives[0].joints0)(1, 0) = 2; }},
      {"skins[0].inverseBindMatrices", [](Document& d) { d.skins[0].inverse_bind_matrices.pop_back(); }},
      {"skins[0].joints[1]", [](Document& d) { d.skins[0].joints[1] = 1; }},
      {"nodes[2].parent", [](Document& d) { d.nodes[2].parent.reset(); }},
      {"nodes[1].children[1]", [](Document& d) { d.nodes[1].children.push_back(2); }},
      {"nodes[0].matrix",
       [](Document& d) {
         d.nodes[0].scale = {2, 2, 2};
       }},
      {"animations[0].samplers[0].input", [](Document& d) { d.animations[0].samplers[0].times[1] = 0.0f; }},
      {"animations[0].samplers[1].output", [](Document& d) { d.animations[0].samplers[1].values.pop_back(); }},
      {"scenes[0].nodes[0]", [](Document& d) { d.scenes[0].nodes[0] = 2; }},
  };
  for (const Case& c : cases) {
    Document d = fixtures::skinned_quad();
    c.edit(d);
    auto bytes = encode_glb(d);
    ASSERT_FALSE(bytes) << c.field;
    EXPECT_EQ(bytes.error().kind(), ErrorKind::kInvalid) << c.field;
    EXPECT_EQ(bytes.error().field(), c.field) << bytes.error().message();
  }
}

TEST(GltfRoundTrip, HierarchyCycleIsRefused) {
  Document d;
  d.nodes.resize(3);
  d.nodes[0].children = {1};
  d.nodes[1].children = {2};
  d.nodes[2].children = {1};  // 1 → 2 → 1; and 1 has two parents
  d = link_parents(std::move(d));
  Status s = validate(d, "cycle");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "nodes[2].children[0]");
  d.nodes[0].children.clear();  // now 1 and 2 form a pure cycle
  d = link_parents(std::move(d));
  s = validate(d, "cycle");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().what().find("cycle"), std::string::npos) << s.error().message();
}

}  // namespace
}  // namespace avateer::gltf
