// Materials (base colour factor) and the root `extensions` object (JSON text in the normal form):
// read from hand-written glTF, written back, refused when malformed.
#include <gtest/gtest.h>

#include "avateer/gltf_io/io.h"
#include "gltf_fixtures.h"

namespace avateer::gltf {
namespace {

using fixtures::JsonAsset;
using nlohmann::json;

// The quad with its two triangles.
void quad(JsonAsset& a) {
  a.quad_mesh();
  a.json["meshes"][0]["primitives"][0]["indices"] = a.accessor(a.view(fixtures::kQuadIndices), 5125, "SCALAR", 6);
}

json vrm_like() {
  return {{"specVersion", "1.0"},
          {"humanoid", {{"humanBones", {{"hips", {{"node", 0}}}, {"head", {{"node", 2}}}}}}},
          {"meta",
           {{"name", "quad"}, {"authors", {"a", "b"}}, {"scale", 1.5}, {"empty", json::object()}, {"nothing", nullptr}, {"list", json::array()}}}};
}

TEST(GltfExtensions, RootExtensionsAreReadAsNormalJsonText) {
  JsonAsset a;
  quad(a);
  a.json["extensionsUsed"] = {"VRMC_vrm", "EXT_other"};
  a.json["extensions"] = {{"VRMC_vrm", vrm_like()}, {"EXT_other", json::object()}};
  for (const std::string& form : {a.gltf(), a.glb()}) {
    auto d = parse_gltf(form, "vrm.gltf");
    ASSERT_TRUE(d) << d.error().message();
    ASSERT_EQ(d->extensions.size(), 2u);
    // Keys sorted, null and empty containers dropped, floats kept exactly, integers as integers.
    EXPECT_EQ(d->extensions.at("VRMC_vrm"), R"({"humanoid":{"humanBones":{"head":{"node":2},"hips":{"node":0}}},)"
                                            R"("meta":{"authors":["a","b"],"name":"quad","scale":1.5},"specVersion":"1.0"})");
    EXPECT_EQ(d->extensions.at("EXT_other"), "{}");
    EXPECT_EQ(json::parse(d->extensions.at("VRMC_vrm"))["humanoid"]["humanBones"]["head"]["node"], 2);
  }
}

TEST(GltfExtensions, NormalFormIsIdempotentAndMatchesTheReader) {
  const std::string text = vrm_like().dump(2);
  auto n = normal_extension_json(text);
  ASSERT_TRUE(n) << n.error().message();
  EXPECT_EQ(normal_extension_json(*n).value(), *n);
  JsonAsset a;
  quad(a);
  a.json["extensions"] = {{"VRMC_vrm", vrm_like()}};
  EXPECT_EQ(parse_gltf(a.gltf(), "vrm.gltf").value().extensions.at("VRMC_vrm"), *n);
  // Floats stay floats (1.0 is not turned into 1), integers are integers.
  EXPECT_EQ(normal_extension_json(R"({"b":1.0,"a":2})").value(), R"({"a":2,"b":1.0})");
  EXPECT_FALSE(normal_extension_json("[1]"));
  EXPECT_EQ(normal_extension_json("[1]").error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(normal_extension_json("{").error().kind(), ErrorKind::kParse);
}

TEST(GltfExtensions, MaterialsAndExtensionsSurviveTheRoundTrip) {
  Document d = fixtures::skinned_quad();
  d.materials = {Material{"Main", Eigen::Vector4f(0.59f, 0.29f, 0.038f, 1.0f)}, Material{"", Eigen::Vector4f::Ones()}};
  d.meshes[0].primitives[0].material = 0;
  d.extensions["VRMC_vrm"] = normal_extension_json(vrm_like().dump()).value();
  d.extensions["VRM"] = normal_extension_json(R"({"humanoid":{"humanBones":[{"bone":"hips","node":1}]}})").value();
  auto bytes = encode_glb(d);
  ASSERT_TRUE(bytes) << bytes.error().message();
  const json j = fixtures::glb_json(*bytes);
  EXPECT_EQ(j["extensionsUsed"], json({"VRM", "VRMC_vrm"}));
  EXPECT_EQ(j["extensions"]["VRM"]["humanoid"]["humanBones"][0]["node"], 1);
  EXPECT_EQ(j["materials"][0]["name"], "Main");
  EXPECT_EQ(j["meshes"][0]["primitives"][0]["material"], 0);
  auto back = parse_gltf(*bytes, "back.glb");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(first_difference(d, *back), std::nullopt);
  EXPECT_EQ(back->materials[0].base_color, d.materials[0].base_color);
  // Equality notices a changed extension, material and material index.
  Document e = d;
  e.extensions["VRM"] = "{}";
  EXPECT_NE(first_difference(d, e), std::nullopt);
  e = d;
  e.materials[1].base_color.x() = 0.5f;
  EXPECT_NE(first_difference(d, e), std::nullopt);
  e = d;
  e.meshes[0].primitives[0].material.reset();
  EXPECT_NE(first_difference(d, e), std::nullopt);
}

TEST(GltfExtensions, ValidateRefusesBadMaterialsAndExtensionText) {
  struct Case {
    const char* field;
    std::function<void(Document&)> edit;
  };
  const std::vector<Case> cases = {
      {"meshes[0].primitives[0].material", [](Document& d) { d.meshes[0].primitives[0].material = 0; }},
      {"materials[0].pbrMetallicRoughness.baseColorFactor",
       [](Document& d) {
         d.materials = {Material{"m", Eigen::Vector4f(1, std::numeric_limits<float>::infinity(), 1, 1)}};
       }},
      {"extensions.VRM", [](Document& d) { d.extensions["VRM"] = "{ \"a\": 1 }"; }},  // not the normal form
      {"extensions.VRM", [](Document& d) { d.extensions["VRM"] = "[1]"; }},
      {"extensions.VRM", [](Document& d) { d.extensions["VRM"] = "{"; }},
      {"extensions", [](Document& d) { d.extensions[""] = "{}"; }},
  };
  for (const Case& c : cases) {
    Document d = fixtures::skinned_quad();
    c.edit(d);
    Status s = validate(d, "doc");
    ASSERT_FALSE(s) << c.field;
    EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid) << c.field;
    EXPECT_EQ(s.error().field(), c.field) << s.error().message();
  }
}

TEST(GltfExtensions, MaterialsAreReadWithTheirBaseColour) {
  JsonAsset a;
  quad(a);
  a.json["materials"] = {{{"name", "Grey"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.25, 0.5, 0.75, 1.0}}}}}, {{"name", "textured"}}};
  a.json["meshes"][0]["primitives"][0]["material"] = 1;
  auto d = parse_gltf(a.gltf(), "materials.gltf");
  ASSERT_TRUE(d) << d.error().message();
  ASSERT_EQ(d->materials.size(), 2u);
  EXPECT_EQ(d->materials[0].name, "Grey");
  EXPECT_EQ(d->materials[0].base_color, Eigen::Vector4f(0.25f, 0.5f, 0.75f, 1.0f));
  EXPECT_EQ(d->materials[1].base_color, Eigen::Vector4f::Ones());  // the glTF default
  EXPECT_EQ(d->meshes[0].primitives[0].material, std::optional<std::size_t>(1));
  a.json["meshes"][0]["primitives"][0]["material"] = 2;
  auto bad = parse_gltf(a.gltf(), "materials.gltf");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "meshes[0].primitives[0].material");
}

}  // namespace
}  // namespace avateer::gltf
