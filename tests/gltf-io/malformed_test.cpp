// Malformed and hostile inputs: each gives an Error naming the source and the field, and none
// crashes. Regression tests for what tinygltf 2.7 does not check are marked "tinygltf".
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "avateer/gltf_io/io.h"
#include "gltf_fixtures.h"

namespace avateer::gltf {
namespace {

using fixtures::JsonAsset;
using fixtures::kQuadIndices;
using nlohmann::json;

constexpr int kUByte = 5121, kUInt = 5125, kFloat = 5126;

json& primitive0(JsonAsset& a) { return a.json["meshes"][0]["primitives"][0]; }

// A valid indexed quad to break.
JsonAsset quad() {
  JsonAsset a;
  a.quad_mesh();
  primitive0(a)["indices"] = a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6);
  return a;
}

Error refused(const std::string& bytes, ErrorKind kind, const std::string& field, const ReadOptions& options = {}) {
  auto d = parse_gltf(bytes, "bad.gltf", options);
  EXPECT_FALSE(d) << "expected an error at " << field;
  if (d) return Error(ErrorKind::kInvalid, "", "", "parsed");
  EXPECT_EQ(d.error().kind(), kind) << d.error().message();
  EXPECT_EQ(d.error().field(), field) << d.error().message();
  EXPECT_EQ(d.error().source(), "bad.gltf");
  return d.error();
}

void put_u32(std::string& s, std::size_t offset, std::uint32_t v) { std::memcpy(s.data() + offset, &v, 4); }
std::uint32_t get_u32(const std::string& s, std::size_t offset) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + offset, 4);
  return v;
}

std::string fixture_glb() { return encode_glb(fixtures::skinned_quad()).value(); }

TEST(GltfMalformed, EveryTruncationOfAGlbIsRefused) {
  const std::string glb = fixture_glb();
  for (std::size_t cut = 0; cut < glb.size(); ++cut) {
    auto d = parse_gltf(glb.substr(0, cut), "cut.glb");
    ASSERT_FALSE(d) << "cut at " << cut;
    EXPECT_EQ(d.error().kind(), ErrorKind::kParse) << cut;
    const std::string expected = cut < 4 ? "header.magic" : cut < 12 ? "header" : "header.length";
    EXPECT_EQ(d.error().field(), expected) << cut << ": " << d.error().message();
  }
}

TEST(GltfMalformed, TruncationsWithAConsistentHeaderAreRefusedByChunk) {
  // A truncated file whose header length was "fixed up" to match: the chunk lengths catch it.
  const std::string glb = fixture_glb();
  const std::size_t json_end = 20 + get_u32(glb, 12);
  for (std::size_t cut = 20; cut < glb.size(); ++cut) {
    if (cut == json_end) continue;  // a GLB without its BIN chunk is well-formed (then invalid)
    std::string s = glb.substr(0, cut);
    put_u32(s, 8, static_cast<std::uint32_t>(cut));
    auto d = parse_gltf(s, "cut.glb");
    ASSERT_FALSE(d) << cut;
    EXPECT_EQ(d.error().kind(), ErrorKind::kParse) << cut;
    EXPECT_EQ(d.error().field().rfind("chunks[", 0), 0u) << cut << ": " << d.error().message();
  }
}

TEST(GltfMalformed, BadMagicAndVersion) {
  std::string glb = fixture_glb();
  glb[3] = 'X';
  refused(glb, ErrorKind::kParse, "header.magic");
  glb = fixture_glb();
  put_u32(glb, 4, 1);
  refused(glb, ErrorKind::kVersion, "header.version");
  refused("", ErrorKind::kParse, "header.magic");
  refused("\x89PNG\r\n", ErrorKind::kParse, "header.magic");
  refused("{ \"asset\": ", ErrorKind::kParse, "");
  refused(R"({"asset": {"version": "1.0"}})", ErrorKind::kVersion, "asset.version");
}

TEST(GltfMalformed, BinChunkReachingPastTheFileByItsOwnHeader) {
  // tinygltf 2.7 compares the BIN length with the file length without the 8-byte chunk header,
  // so this chunk would make it read 8 bytes past the input. The pre-check refuses it.
  std::string glb = fixture_glb();
  const std::size_t bin_header = 20 + get_u32(glb, 12);
  put_u32(glb, bin_header, get_u32(glb, bin_header) + 8);
  refused(glb, ErrorKind::kParse, "chunks[1].length");
  glb = fixture_glb();
  put_u32(glb, bin_header, 6);  // not a multiple of 4
  refused(glb, ErrorKind::kParse, "chunks[1].length");
  glb = fixture_glb();
  put_u32(glb, bin_header + 4, 0x12345678);
  refused(glb, ErrorKind::kParse, "chunks[1].type");
  glb = fixture_glb();
  put_u32(glb, 16, 0x12345678);
  refused(glb, ErrorKind::kParse, "chunks[0].type");
}

TEST(GltfMalformed, GlbBufferOfLengthZero) {
  // tinygltf 2.7 throws std::out_of_range (vector::at(0) on an empty vector) for this; it is
  // caught at the module edge and reported.
  JsonAsset a = quad();
  std::string glb = a.glb();
  const std::uint32_t json_length = get_u32(glb, 12);
  std::string text = glb.substr(20, json_length);
  const std::string from = "\"byteLength\":" + std::to_string(a.bin.size()) + "}]";
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << text;
  std::string to = "\"byteLength\":0}]";
  to.resize(from.size(), ' ');
  text.replace(at, from.size(), to);
  glb.replace(20, json_length, text);
  auto d = parse_gltf(glb, "bad.gltf");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().source(), "bad.gltf");
}

TEST(GltfMalformed, AccessorReachingOutsideItsView) {
  JsonAsset a = quad();
  a.json["accessors"][0]["count"] = 5;  // the view holds 4 VEC3 floats
  const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.POSITION");
  EXPECT_NE(e.what().find("accessors[0]"), std::string::npos) << e.message();
  EXPECT_NE(e.what().find("outside bufferViews[0]"), std::string::npos) << e.message();
  a = quad();
  a.json["accessors"][0]["byteOffset"] = 4;
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.POSITION");
}

TEST(GltfMalformed, ViewReachingOutsideItsBuffer) {
  JsonAsset a = quad();
  a.json["bufferViews"][1]["byteOffset"] = 1u << 30;  // the indices' view
  const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].indices");
  EXPECT_NE(e.what().find("bufferViews[1]"), std::string::npos) << e.message();
  a = quad();
  a.json["bufferViews"][0]["byteLength"] = 1000;
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.POSITION");
  a = quad();
  a.json["bufferViews"][0]["byteStride"] = 4;  // a legal stride, but smaller than a VEC3 of floats
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.POSITION");
  a = quad();
  a.json["bufferViews"][0]["buffer"] = 3;
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.POSITION");
}

TEST(GltfMalformed, AccessorIndexOutOfRange) {
  JsonAsset a = quad();
  primitive0(a)["attributes"]["NORMAL"] = 99;
  const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.NORMAL");
  EXPECT_NE(e.what().find("99"), std::string::npos);
}

TEST(GltfMalformed, VertexIndexBeyondTheVertexCount) {
  JsonAsset a = quad();
  primitive0(a)["indices"] = a.accessor(a.view(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 9}), kUByte, "SCALAR", 6);
  const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].indices");
  EXPECT_NE(e.what().find("index 9 at position 5"), std::string::npos) << e.message();
}

TEST(GltfMalformed, NanPositionsAndDeltas) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  JsonAsset a;
  const int pos = a.floats({0, 0, 0, 1, nan, 0, 1, 1, 0, 0, 1, 0}, "VEC3");
  a.json["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", pos}}}, {"indices", a.accessor(a.view(kQuadIndices), kUInt, "SCALAR", 6)}}}}}};
  const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.POSITION");
  EXPECT_NE(e.what().find("vertex 1"), std::string::npos) << e.message();

  a = quad();
  const int ok = a.floats(std::vector<float>(12, 0.0f), "VEC3");
  std::vector<float> bad(12, 0.0f);
  bad[7] = std::numeric_limits<float>::infinity();
  primitive0(a)["targets"] = {{{"POSITION", ok}}, {{"POSITION", a.floats(bad, "VEC3")}}};
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].targets[1].POSITION");
}

TEST(GltfMalformed, MorphTargetCountDiffersFromThePrimitive) {
  JsonAsset a = quad();
  const int four = a.floats(std::vector<float>(12, 0.0f), "VEC3");
  const int three = a.floats(std::vector<float>(9, 0.0f), "VEC3");
  primitive0(a)["targets"] = {{{"POSITION", four}}, {{"POSITION", four}}, {{"POSITION", three}}};
  const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].targets[2].POSITION");
  EXPECT_NE(e.what().find("count 3"), std::string::npos) << e.message();
  EXPECT_NE(e.what().find("vertex count 4"), std::string::npos) << e.message();
  primitive0(a)["targets"] = {{{"POSITION", four}}, {{"NORMAL", three}}};
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].targets[1].NORMAL");
}

TEST(GltfMalformed, TargetNamesAndWeightsThatDisagree) {
  JsonAsset a = quad();
  const int t = a.floats(std::vector<float>(12, 0.0f), "VEC3");
  primitive0(a)["targets"] = {{{"POSITION", t}}, {{"POSITION", t}}};
  a.json["meshes"][0]["extras"] = {{"targetNames", {"only one"}}};
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].extras.targetNames");
  a.json["meshes"][0]["extras"] = {{"targetNames", {"a", 7}}};
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].extras.targetNames[1]");
  a.json["meshes"][0]["extras"] = {{"targetNames", "a"}};
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].extras.targetNames");
  a.json["meshes"][0].erase("extras");
  a.json["meshes"][0]["weights"] = {1.0};
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].weights");
}

TEST(GltfMalformed, JointsBeyondTheSkinAndBadFormats) {
  JsonAsset a = quad();
  primitive0(a)["attributes"]["JOINTS_0"] =
      a.accessor(a.view(std::vector<std::uint8_t>{0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0}), kUByte, "VEC4", 4);
  primitive0(a)["attributes"]["WEIGHTS_0"] = a.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4");
  a.json["nodes"] = {{{"mesh", 0}, {"skin", 0}}, {{"name", "j0"}}, {{"name", "j1"}}};
  a.json["scenes"] = {{{"nodes", {0, 1, 2}}}};
  a.json["skins"] = {{{"joints", {1, 2}}}};  // joint index 2 at vertex 2 is out of range
  const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.JOINTS_0");
  EXPECT_NE(e.what().find("vertex 2"), std::string::npos) << e.message();
  a.json["skins"] = {{{"joints", {1, 2, 0}}}};
  EXPECT_TRUE(parse_gltf(a.gltf(), "ok.gltf"));
  primitive0(a)["attributes"]["JOINTS_0"] = a.floats(std::vector<float>(16, 0.0f), "VEC4");
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].attributes.JOINTS_0");
}

TEST(GltfMalformed, SparseIndicesOutOfOrderOrRange) {
  for (const std::vector<std::uint8_t>& indices : {std::vector<std::uint8_t>{2, 1}, std::vector<std::uint8_t>{1, 4}}) {
    JsonAsset a = quad();
    const int t = a.accessor(-1, kFloat, "VEC3", 4);
    a.json["accessors"][t]["sparse"] = {{"count", 2},
                                        {"indices", {{"bufferView", a.view(indices)}, {"componentType", kUByte}}},
                                        {"values", {{"bufferView", a.view(std::vector<float>(6, 1.0f))}}}};
    primitive0(a)["targets"] = {{{"POSITION", t}}};
    const Error e = refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].targets[0].POSITION");
    EXPECT_NE(e.what().find("sparse.indices[1]"), std::string::npos) << e.message();
  }
  JsonAsset a = quad();
  const int t = a.accessor(-1, kFloat, "VEC3", 4);
  a.json["accessors"][t]["sparse"] = {{"count", 3},  // values view holds 2
                                      {"indices", {{"bufferView", a.view(std::vector<std::uint8_t>{0, 1, 2})}, {"componentType", kUByte}}},
                                      {"values", {{"bufferView", a.view(std::vector<float>(6, 1.0f))}}}};
  primitive0(a)["targets"] = {{{"POSITION", t}}};
  refused(a.gltf(), ErrorKind::kInvalid, "meshes[0].primitives[0].targets[0].POSITION");
}

TEST(GltfMalformed, HierarchyErrorsInTheFile) {
  JsonAsset a;
  a.json["nodes"] = {{{"children", {1}}}, {{"children", {2}}}, {{"children", {1}}}};
  refused(a.gltf(), ErrorKind::kInvalid, "nodes[2].children[0]");
  a.json["nodes"] = {{{"children", {5}}}};
  refused(a.gltf(), ErrorKind::kInvalid, "nodes[0].children[0]");
  a.json["nodes"] = {{{"children", {0}}}};
  refused(a.gltf(), ErrorKind::kInvalid, "nodes[0].children[0]");
  a.json["nodes"] = {{{"mesh", 3}}};
  refused(a.gltf(), ErrorKind::kInvalid, "nodes[0].mesh");
  a.json["nodes"] = {{{"rotation", {0, 0, 1}}}};
  refused(a.gltf(), ErrorKind::kInvalid, "nodes[0].rotation");
  a.json["nodes"] = {{{"translation", {0, 1e39, 0}}}};  // finite double, infinite float
  refused(a.gltf(), ErrorKind::kInvalid, "nodes[0].translation");
}

TEST(GltfMalformed, UnsupportedContent) {
  JsonAsset a = quad();
  primitive0(a)["mode"] = 1;  // lines
  refused(a.gltf(), ErrorKind::kUnsupported, "meshes[0].primitives[0].mode");
  a = quad();
  a.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  a.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  refused(a.gltf(), ErrorKind::kUnsupported, "extensionsRequired");
  a = quad();
  a.json["animations"] = {{{"samplers", {{{"input", 0}, {"output", 0}, {"interpolation", "BEZIER"}}}}, {"channels", json::array()}}};
  refused(a.gltf(), ErrorKind::kInvalid, "animations[0].samplers[0].interpolation");
}

TEST(GltfMalformed, LimitsOnSizeDepthAndDecodedValues) {
  JsonAsset a = quad();
  ReadOptions small;
  small.max_input_bytes = 100;
  refused(a.gltf(), ErrorKind::kTooLarge, "", small);

  a = quad();
  json deep = json::array();
  for (int i = 0; i < 200; ++i) deep = json::array({deep});
  a.json["extras"] = deep;
  refused(a.gltf(), ErrorKind::kTooLarge, "json");

  // A billion zero positions need no bytes in the file; the decode budget stops them.
  a = quad();
  a.json["accessors"][0].erase("bufferView");
  a.json["accessors"][0]["count"] = 1000000000;
  refused(a.gltf(), ErrorKind::kTooLarge, "meshes[0].primitives[0].attributes.POSITION");
  // The same accessor used by many primitives counts each time.
  a = quad();
  ReadOptions budget;
  budget.max_decoded_values = 12 * 3 + 6 * 3;  // three primitives' positions and indices
  const json prim = primitive0(a);
  a.json["meshes"][0]["primitives"] = {prim, prim, prim};
  EXPECT_TRUE(parse_gltf(a.gltf(), "ok.gltf", budget));
  a.json["meshes"][0]["primitives"].push_back(prim);
  refused(a.gltf(), ErrorKind::kTooLarge, "meshes[0].primitives[3].attributes.POSITION", budget);
}

TEST(GltfMalformed, RandomMutationsNeverCrash) {
  // A deterministic miniature of the fuzzer: flip bytes of a valid GLB and of a valid .gltf.
  // Whatever parses must also write and read back equal.
  const std::string glb = fixture_glb();
  const std::string text = quad().gltf();
  std::mt19937 rng(20240601);
  int parsed = 0;
  for (int round = 0; round < 1500; ++round) {
    std::string s = round % 2 ? glb : text;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) s[rng() % s.size()] = static_cast<char>(rng() & 0xff);
    auto d = parse_gltf(s, "mutant");
    if (!d) {
      EXPECT_FALSE(d.error().message().empty());
      continue;
    }
    ++parsed;
    auto again = encode_glb(*d);
    ASSERT_TRUE(again) << again.error().message();
    auto back = parse_gltf(*again, "mutant-again");
    ASSERT_TRUE(back) << back.error().message();
    EXPECT_EQ(first_difference(*d, *back), std::nullopt);
  }
  EXPECT_GT(parsed, 0);  // some flips land in padding or values and still parse
}

}  // namespace
}  // namespace avateer::gltf
