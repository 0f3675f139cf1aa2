// Reading hand-written glTF: index widths, sparse accessors, normalized attributes, interleaving,
// strips and fans, external buffers, extras.targetNames.
#include <gtest/gtest.h>

#include <fstream>

#include "avateer/data_schema/files.h"
#include "avateer/gltf_io/io.h"
#include "gltf_fixtures.h"
#include "testing.h"

namespace avateer::gltf {
namespace {

using fixtures::JsonAsset;
using fixtures::kQuadIndices;
using nlohmann::json;

constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

json& primitive0(JsonAsset& a) { return a.json["meshes"][0]["primitives"][0]; }

std::vector<std::uint8_t> index_bytes(const std::vector<std::uint32_t>& idx, int component_type) {
  std::vector<std::uint8_t> out;
  for (std::uint32_t i : idx) {
    const std::size_t width = component_type == kUByte ? 1 : component_type == kUShort ? 2 : 4;
    for (std::size_t b = 0; b < width; ++b) out.push_back(static_cast<std::uint8_t>(i >> (8 * b)));
  }
  return out;
}

Document parse_ok(const std::string& bytes, const std::string& name) {
  auto d = parse_gltf(bytes, name);
  EXPECT_TRUE(d) << d.error().message();
  return d ? *d : Document{};
}

class IndexWidth : public ::testing::TestWithParam<int> {};

TEST_P(IndexWidth, ReadsAsZeroBasedUint32FromGltfAndGlb) {
  JsonAsset a;
  a.quad_mesh();
  // Four junk bytes first, so that the accessor's byteOffset is exercised too.
  std::vector<std::uint8_t> bytes = {0xff, 0xff, 0xff, 0xff};
  const auto idx = index_bytes(kQuadIndices, GetParam());
  bytes.insert(bytes.end(), idx.begin(), idx.end());
  primitive0(a)["indices"] = a.accessor(a.view_bytes(bytes), GetParam(), "SCALAR", 6, 4);
  for (const std::string& form : {a.gltf(), a.glb()}) {
    const Document d = parse_ok(form, "indices.gltf");
    ASSERT_EQ(d.meshes.size(), 1u);
    EXPECT_EQ(d.meshes[0].primitives[0].indices, kQuadIndices);
    EXPECT_EQ(d.meshes[0].primitives[0].positions.rows(), 4);
    EXPECT_EQ(d.meshes[0].primitives[0].positions(2, 1), 1.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(Widths, IndexWidth, ::testing::Values(kUByte, kUShort, kUInt));

TEST(GltfRead, IndicesMustBeUnsignedScalars) {
  JsonAsset a;
  a.quad_mesh();
  primitive0(a)["indices"] = a.accessor(a.view(std::vector<float>(6, 0.0f)), kFloat, "SCALAR", 6);
  auto d = parse_gltf(a.gltf(), "float-indices.gltf");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().field(), "meshes[0].primitives[0].indices");
}

TEST(GltfRead, SparseMorphTargetsWithAndWithoutBufferView) {
  JsonAsset a;
  a.quad_mesh();
  // targets[0]: no bufferView (all zeros), sparse rows 1 and 3.
  const int ind0 = a.view(std::vector<std::uint8_t>{1, 3});
  const int val0 = a.view(std::vector<float>{0, 0, 1, 0, 0, 2});
  const int t0 = a.accessor(-1, kFloat, "VEC3", 4);
  a.json["accessors"][t0]["sparse"] = {
      {"count", 2}, {"indices", {{"bufferView", ind0}, {"componentType", kUByte}}}, {"values", {{"bufferView", val0}}}};
  // targets[1]: dense 0.5 everywhere, sparse replaces row 0 (indices as UNSIGNED_INT, with offsets).
  const int t1 = a.floats(std::vector<float>(12, 0.5f), "VEC3");
  const int ind1 = a.view(std::vector<std::uint32_t>{77, 0});
  const int val1 = a.view(std::vector<float>{-1, -1, -1, 9, 9, 9});
  a.json["accessors"][t1]["sparse"] = {{"count", 1},
                                       {"indices", {{"bufferView", ind1}, {"byteOffset", 4}, {"componentType", kUInt}}},
                                       {"values", {{"bufferView", val1}, {"byteOffset", 12}}}};
  primitive0(a)["targets"] = {{{"POSITION", t0}}, {{"POSITION", t1}}};
  primitive0(a)["indices"] = a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6);
  a.json["meshes"][0]["extras"] = {{"targetNames", {"Open", "Wide"}}};
  a.json["meshes"][0]["weights"] = {0.5, 0.0};

  const Document d = parse_ok(a.gltf(), "sparse.gltf");
  ASSERT_EQ(d.meshes.size(), 1u);
  const Mesh& m = d.meshes[0];
  EXPECT_EQ(m.target_names, (std::vector<std::string>{"Open", "Wide"}));
  EXPECT_EQ(m.weights, (std::vector<float>{0.5f, 0.0f}));
  ASSERT_EQ(m.primitives[0].targets.size(), 2u);
  Vectors3 expected0 = Vectors3::Zero(4, 3);
  expected0.row(1) << 0, 0, 1;
  expected0.row(3) << 0, 0, 2;
  EXPECT_EQ(m.primitives[0].targets[0].position_deltas, expected0);
  Vectors3 expected1 = Vectors3::Constant(4, 3, 0.5f);
  expected1.row(0) << 9, 9, 9;
  EXPECT_EQ(m.primitives[0].targets[1].position_deltas, expected1);
  EXPECT_FALSE(m.primitives[0].targets[0].normal_deltas.has_value());
}

TEST(GltfRead, MeshWithoutWeightsOrNamesGetsZerosAndNoNames) {
  JsonAsset a;
  a.quad_mesh();
  primitive0(a)["indices"] = a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6);
  primitive0(a)["targets"] = {{{"POSITION", a.floats(std::vector<float>(12, 0.0f), "VEC3")}}};
  const Document d = parse_ok(a.gltf(), "plain.gltf");
  EXPECT_EQ(d.meshes[0].weights, (std::vector<float>{0.0f}));
  EXPECT_TRUE(d.meshes[0].target_names.empty());
}

TEST(GltfRead, NormalizedIntegerAttributesBecomeFloats) {
  JsonAsset a;
  a.quad_mesh();
  json& p = primitive0(a);
  p["indices"] = a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6);
  // UV as normalized unsigned bytes, 2 bytes per element padded to a stride of 4.
  p["attributes"]["TEXCOORD_0"] =
      a.accessor(a.view(std::vector<std::uint8_t>{0, 255, 0, 0, 255, 255, 0, 0, 255, 0, 0, 0, 0, 0, 0, 0}, 4), kUByte, "VEC2", 4, 0, true);
  // Normals as normalized signed bytes: 127 → 1, -128 → max(-128/127, -1) = -1.
  p["attributes"]["NORMAL"] =
      a.accessor(a.view(std::vector<std::int8_t>{0, 0, 127, 0, 0, 0, -128, 0, 0, 127, 0, 0, -127, 0, 0, 0}, 4), kByte, "VEC3", 4, 0, true);
  // Weights as normalized unsigned shorts; joints as unsigned bytes.
  p["attributes"]["WEIGHTS_0"] =
      a.accessor(a.view(std::vector<std::uint16_t>{65535, 0, 0, 0, 32768, 32767, 0, 0, 65535, 0, 0, 0, 0, 65535, 0, 0}), kUShort, "VEC4", 4, 0, true);
  p["attributes"]["JOINTS_0"] = a.accessor(a.view(std::vector<std::uint8_t>{0, 0, 0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 3, 1, 0, 0}), kUByte, "VEC4", 4);
  const Document d = parse_ok(a.gltf(), "normalized.gltf");
  const Primitive& prim = d.meshes[0].primitives[0];
  ASSERT_TRUE(prim.uv0 && prim.normals && prim.weights0 && prim.joints0);
  Vectors2 uv(4, 2);
  uv << 0, 1, 1, 1, 1, 0, 0, 0;
  EXPECT_EQ(*prim.uv0, uv);
  EXPECT_EQ(prim.normals->row(0), Eigen::RowVector3f(0, 0, 1));
  EXPECT_EQ(prim.normals->row(1), Eigen::RowVector3f(0, 0, -1));
  EXPECT_EQ(prim.normals->row(3), Eigen::RowVector3f(-1, 0, 0));
  EXPECT_FLOAT_EQ((*prim.weights0)(1, 0), 32768.0f / 65535.0f);
  EXPECT_FLOAT_EQ((*prim.weights0)(1, 1), 32767.0f / 65535.0f);
  EXPECT_EQ((*prim.weights0)(3, 1), 1.0f);
  EXPECT_EQ((*prim.joints0)(3, 0), 3);
  EXPECT_EQ((*prim.joints0)(1, 1), 1);
}

TEST(GltfRead, IntegerWeightsMustBeNormalized) {
  JsonAsset a;
  a.quad_mesh();
  primitive0(a)["indices"] = a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6);
  primitive0(a)["attributes"]["WEIGHTS_0"] = a.accessor(a.view(std::vector<std::uint8_t>(16, 255)), kUByte, "VEC4", 4);
  primitive0(a)["attributes"]["JOINTS_0"] = a.accessor(a.view(std::vector<std::uint8_t>(16, 0)), kUByte, "VEC4", 4);
  auto d = parse_gltf(a.gltf(), "w.gltf");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().field(), "meshes[0].primitives[0].attributes.WEIGHTS_0");
}

TEST(GltfRead, InterleavedPositionsAndNormals) {
  JsonAsset a;
  std::vector<float> interleaved;
  for (int v = 0; v < 4; ++v) {
    for (int c = 0; c < 3; ++c) interleaved.push_back(fixtures::kQuadPositions[v * 3 + c]);
    interleaved.insert(interleaved.end(), {0.0f, static_cast<float>(v), 1.0f});
  }
  const int view = a.view(interleaved, 24);
  const int pos = a.accessor(view, kFloat, "VEC3", 4, 0);
  const int nrm = a.accessor(view, kFloat, "VEC3", 4, 12);
  a.json["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6)}}}}}};
  const Document d = parse_ok(a.gltf(), "interleaved.gltf");
  const Primitive& p = d.meshes[0].primitives[0];
  EXPECT_EQ(p.positions, Eigen::Map<const Vectors3>(fixtures::kQuadPositions.data(), 4, 3));
  EXPECT_EQ(p.normals->row(3), Eigen::RowVector3f(0, 3, 1));
}

TEST(GltfRead, StripsAndFansBecomeTriangleLists) {
  // glTF: strip triangle i = (p[i], p[i+1+i%2], p[i+2-i%2]); fan triangle i = (p[i+1], p[i+2], p[0]).
  struct Case {
    int mode;
    std::vector<std::uint32_t> in, out;
  };
  for (const Case& c : {Case{5, {0, 1, 3, 2}, {0, 1, 3, 1, 2, 3}}, Case{6, {0, 1, 2, 3}, {1, 2, 0, 2, 3, 0}}}) {
    JsonAsset a;
    a.quad_mesh();
    primitive0(a)["mode"] = c.mode;
    primitive0(a)["indices"] = a.accessor(a.view(c.in), kUInt, "SCALAR", 4);
    const Document d = parse_ok(a.gltf(), "strip.gltf");
    EXPECT_EQ(d.meshes[0].primitives[0].indices, c.out) << "mode " << c.mode;
  }
}

TEST(GltfRead, PrimitiveWithoutIndicesGetsSequentialOnes) {
  JsonAsset a;
  const int pos = a.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  a.json["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", pos}}}}}}}};
  const Document d = parse_ok(a.gltf(), "tri.gltf");
  EXPECT_EQ(d.meshes[0].primitives[0].indices, (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(GltfRead, SkinWithoutInverseBindMatricesGetsIdentities) {
  JsonAsset a;
  a.json["nodes"] = {{{"name", "a"}, {"children", {1}}}, {{"name", "b"}}};
  a.json["skins"] = {{{"joints", {0, 1}}}};
  const Document d = parse_ok(a.gltf(), "skin.gltf");
  ASSERT_EQ(d.skins.size(), 1u);
  ASSERT_EQ(d.skins[0].inverse_bind_matrices.size(), 2u);
  EXPECT_TRUE(d.skins[0].inverse_bind_matrices[1].isIdentity());
  EXPECT_FALSE(d.skins[0].skeleton.has_value());
  EXPECT_EQ(d.nodes[1].parent, std::optional<std::size_t>(0));
  EXPECT_FALSE(d.nodes[0].parent.has_value());
}

TEST(GltfRead, AnimationWithNormalizedRotationOutput) {
  JsonAsset a;
  a.json["nodes"] = json::array({json::object()});
  const int times = a.floats({0.0f, 1.0f}, "SCALAR");
  const int rot = a.accessor(a.view(std::vector<std::int16_t>{0, 0, 0, 32767, 0, 32767, 0, 0}), kShort, "VEC4", 2, 0, true);
  a.json["animations"] = {{{"name", "spin"},
                           {"samplers", {{{"input", times}, {"output", rot}, {"interpolation", "STEP"}}}},
                           {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}}};
  const Document d = parse_ok(a.gltf(), "anim.gltf");
  ASSERT_EQ(d.animations.size(), 1u);
  const Animation& anim = d.animations[0];
  EXPECT_EQ(anim.name, "spin");
  EXPECT_EQ(anim.samplers[0].interpolation, Interpolation::kStep);
  EXPECT_EQ(anim.samplers[0].times, (std::vector<float>{0.0f, 1.0f}));
  EXPECT_EQ(anim.samplers[0].values, (std::vector<float>{0, 0, 0, 1, 0, 1, 0, 0}));
  EXPECT_EQ(anim.channels[0].node, std::optional<std::size_t>(0));
  EXPECT_EQ(anim.channels[0].path, AnimationPath::kRotation);
}

TEST(GltfRead, ExternalBufferBesideTheGltf) {
  testing::ScratchDir dir;
  JsonAsset a;
  a.quad_mesh();
  primitive0(a)["indices"] = a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6);
  const std::string bin(a.bin.begin(), a.bin.end());
  std::filesystem::create_directories(dir / "model/sub");
  ASSERT_TRUE(schema::write_file_atomic(dir / "model/quad.bin", bin));
  ASSERT_TRUE(schema::write_file_atomic(dir / "model/sub/quad.bin", bin));
  ASSERT_TRUE(schema::write_file_atomic(dir / "outside.bin", bin));
  ASSERT_TRUE(schema::write_file_atomic(dir / "model/beside.gltf", a.gltf_with_external("quad.bin")));
  ASSERT_TRUE(schema::write_file_atomic(dir / "model/below.gltf", a.gltf_with_external("sub/quad.bin")));
  ASSERT_TRUE(schema::write_file_atomic(dir / "model/escape.gltf", a.gltf_with_external("../outside.bin")));
  ASSERT_TRUE(schema::write_file_atomic(dir / "model/absolute.gltf", a.gltf_with_external((dir / "outside.bin").string())));
  ASSERT_TRUE(schema::write_file_atomic(dir / "model/missing.gltf", a.gltf_with_external("nothing.bin")));

  for (const char* ok : {"model/beside.gltf", "model/below.gltf"}) {
    auto d = read_gltf(dir / ok);
    ASSERT_TRUE(d) << d.error().message();
    EXPECT_EQ(d->meshes[0].primitives[0].indices, kQuadIndices);
  }
  auto escape = read_gltf(dir / "model/escape.gltf");
  ASSERT_FALSE(escape);
  EXPECT_EQ(escape.error().kind(), ErrorKind::kIo);
  EXPECT_EQ(escape.error().field(), "buffers");
  EXPECT_EQ(escape.error().source(), (dir / "model/escape.gltf").string());
  auto missing = read_gltf(dir / "model/missing.gltf");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("nothing.bin"), std::string::npos) << missing.error().message();
  // An absolute path resolves under the model folder, where there is no such file.
  EXPECT_FALSE(read_gltf(dir / "model/absolute.gltf"));
  // From memory, no external file is read at all.
  auto memory = parse_gltf(a.gltf_with_external("quad.bin"), "upload");
  ASSERT_FALSE(memory);
  EXPECT_EQ(memory.error().kind(), ErrorKind::kUnsupported);
  EXPECT_EQ(memory.error().field(), "buffers");
}

TEST(GltfRead, ImagesAreNeitherDecodedNorRequired) {
  JsonAsset a;
  a.quad_mesh();
  primitive0(a)["indices"] = a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6);
  // An image whose bytes are not an image at all, and one naming a file that does not exist.
  const int junk = a.view(std::vector<std::uint8_t>{1, 2, 3, 4});
  a.json["images"] = {{{"bufferView", junk}, {"mimeType", "image/png"}}, {{"uri", "missing.png"}}};
  const Document d = parse_ok(a.glb(), "images.glb");
  EXPECT_EQ(d.meshes[0].primitives[0].indices, kQuadIndices);
}

TEST(GltfRead, ByteOrderMarkAndWhiteSpaceBeforeJson) {
  JsonAsset a;
  a.json["nodes"] = {{{"name", "only"}}};
  const Document d = parse_ok("\xEF\xBB\xBF \n" + a.gltf(), "bom.gltf");
  ASSERT_EQ(d.nodes.size(), 1u);
  EXPECT_EQ(d.nodes[0].name, "only");
}

}  // namespace
}  // namespace avateer::gltf
