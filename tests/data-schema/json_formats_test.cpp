// Template manifest, annotation and dataset manifest: round trips and malformed inputs.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <functional>

#include "avateer/data_schema/names.h"
#include "fixtures.h"
#include "testing.h"

namespace avateer::schema {
namespace {

using nlohmann::json;

// Parses `text` after applying `edit` to its JSON, and expects an error naming source and field.
template <class Parse>
void expect_rejected(const std::string& text, const std::function<void(json&)>& edit, Parse parse, const std::string& field,
                     ErrorKind kind = ErrorKind::kInvalid) {
  json j = json::parse(text);
  edit(j);
  auto r = parse(j.dump(), "bad.json");
  ASSERT_FALSE(r) << "accepted after the edit for " << field;
  EXPECT_EQ(r.error().kind(), kind) << r.error().message();
  EXPECT_NE(r.error().message().find("bad.json"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().field().find(field), std::string::npos) << "field: " << r.error().field() << " | " << r.error().message();
}

// ---- template manifest ----------------------------------------------------------------------

TEST(TemplateManifest, RoundTrip) {
  testing::ScratchDir dir;
  const TemplateManifest m = fixtures::manifest();
  ASSERT_TRUE(write_template_manifest(dir / "tiny.manifest.json", m));
  auto back = read_template_manifest(dir / "tiny.manifest.json");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, m);
  EXPECT_EQ(back->mesh_path(dir / "tiny.manifest.json"), dir / "tiny.glb");
  EXPECT_EQ(manifest_path_for_mesh("a/b/face.glb"), std::filesystem::path("a/b/face.manifest.json"));
}

TEST(TemplateManifest, UnmatchedVerticesAreNull) {
  TemplateManifest m = fixtures::manifest();
  m.symmetry[2] = std::nullopt;
  m.symmetry[3] = std::nullopt;
  auto text = format_template_manifest(m);
  ASSERT_TRUE(text);
  EXPECT_EQ(json::parse(*text)["symmetry"][2], nullptr);
  auto back = parse_template_manifest(*text, "mem");
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, m);
}

TEST(TemplateManifest, Malformed) {
  const std::string good = format_template_manifest(fixtures::manifest()).value();
  auto parse = [](const std::string& t, const std::string& s) { return parse_template_manifest(t, s); };
  expect_rejected(
      good, [](json& j) { j["version"] = 2; }, parse, "version", ErrorKind::kVersion);
  expect_rejected(
      good, [](json& j) { j["format"] = "avateer.annotation"; }, parse, "format", ErrorKind::kVersion);
  expect_rejected(
      good, [](json& j) { j.erase("id"); }, parse, "id");
  expect_rejected(
      good, [](json& j) { j["mesh"]["vertex_count"] = -3; }, parse, "mesh.vertex_count");
  expect_rejected(
      good, [](json& j) { j["symmetry"].erase(5); }, parse, "symmetry");  // wrong count
  expect_rejected(
      good, [](json& j) { j["symmetry"][0] = 2; }, parse, "symmetry[0]");  // not an involution
  expect_rejected(
      good, [](json& j) { j["groups"]["mouth"][0] = 6; }, parse, "groups.mouth[0]");  // out of range
  expect_rejected(
      good, [](json& j) { j["ibug68"].erase(0); }, parse, "ibug68");
  expect_rejected(
      good, [](json& j) { j["chin_anchor"] = "five"; }, parse, "chin_anchor");
  expect_rejected(
      good, [](json& j) { j["blendshapes"].erase(1); }, parse, "blendshapes[0].name");  // AU12_L without AU12_R
  expect_rejected(
      good, [](json& j) { j["blendshapes"][2]["region"][0] = "nose"; }, parse, "blendshapes[2].region[0]");
  expect_rejected(
      good, [](json& j) { j["blendshapes"][2]["group"] = "mood"; }, parse, "blendshapes[2].group");
  expect_rejected(
      good, [](json& j) { j["blendshapes"][4]["combination"]["AU99"] = 1; }, parse, "blendshapes[4].combination.AU99");
  expect_rejected(
      good, [](json& j) { j["colour"] = "blue"; }, parse, "colour");  // unknown field
  expect_rejected(
      good, [](json& j) { j["mesh"]["units"] = "furlong"; }, parse, "mesh.units");
}

TEST(TemplateManifest, NotJsonIsAParseError) {
  auto r = parse_template_manifest("{\"format\": ", "cut.json");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kParse);
  EXPECT_NE(r.error().message().find("cut.json"), std::string::npos);
}

// ---- annotation -----------------------------------------------------------------------------

TEST(Annotation, RoundTripIsExact) {
  testing::ScratchDir dir;
  const Annotation a = fixtures::annotation();
  ASSERT_TRUE(write_annotation(dir / "photo.avateer.json", a));
  auto back = read_annotation(dir / "photo.avateer.json");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, a);
}

TEST(Annotation, PathsFollowTheNamingRule) {
  EXPECT_EQ(annotation_path_for_image("d/photo.jpg"), std::filesystem::path("d/photo.avateer.json"));
  EXPECT_EQ(annotation_path_for_image("d/photo.jpg", std::filesystem::path("out")), std::filesystem::path("out/photo.avateer.json"));
  EXPECT_EQ(flipped_image_path("d/photo.jpg"), std::filesystem::path("d/photo_flip.jpg"));
  EXPECT_EQ(flipped_annotation_path("d/photo.avateer.json"), std::filesystem::path("d/photo_flip.avateer.json"));
}

TEST(Annotation, Malformed) {
  const std::string good = format_annotation(fixtures::annotation()).value();
  auto parse = [](const std::string& t, const std::string& s) { return parse_annotation(t, s); };
  expect_rejected(
      good, [](json& j) { j["version"] = 0; }, parse, "version", ErrorKind::kVersion);
  expect_rejected(
      good, [](json& j) { j["faces"][0]["landmarks"].erase(5); }, parse, "faces[0].landmarks");  // count != vertex_count
  expect_rejected(
      good, [](json& j) { j["template"]["vertex_count"] = 7; }, parse, "faces[0].landmarks");
  expect_rejected(
      good, [](json& j) { j["faces"][1]["landmarks"][3][0] = "12"; }, parse, "faces[1].landmarks[3][0]");
  expect_rejected(
      good, [](json& j) { j["faces"][1]["landmarks"][3][2] = 2; }, parse, "faces[1].landmarks[3][2]");
  expect_rejected(
      good,
      [](json& j) {
        j["faces"][1]["landmarks"][3] = {1, 2};
      },
      parse, "faces[1].landmarks[3]");
  expect_rejected(
      good,
      [](json& j) {
        j["faces"][0]["pose"]["rotation"] = {1, 1, 0, 0};
      },
      parse, "faces[0].pose.rotation");
  expect_rejected(
      good, [](json& j) { j["faces"][0]["pose"]["scale"] = 0; }, parse, "faces[0].pose.scale");
  expect_rejected(
      good, [](json& j) { j["faces"][0]["camera"]["model"] = "fisheye"; }, parse, "faces[0].camera.model");
  expect_rejected(
      good, [](json& j) { j["faces"][0]["offsets"][0][0] = 99; }, parse, "faces[0].offsets[0][0]");
  expect_rejected(
      good,
      [](json& j) {
        j["faces"][0]["offsets"] = {{4, 0, 0, 0}, {1, 0, 0, 0}};
      },
      parse, "faces[0].offsets[1]");
  expect_rejected(
      good, [](json& j) { j["faces"][0]["origin"] = "guess"; }, parse, "faces[0].origin");
  expect_rejected(
      good, [](json& j) { j["faces"][0]["edit_seconds"] = -1; }, parse, "faces[0].edit_seconds");
  expect_rejected(
      good, [](json& j) { j["image"]["sha256"] = "xyz"; }, parse, "image.sha256");
  expect_rejected(
      good, [](json& j) { j["image"]["width"] = 0; }, parse, "image.width");
  expect_rejected(
      good, [](json& j) { j["faces"][0]["weights"]["bad name"] = 1; }, parse, "faces[0].weights");
}

TEST(Annotation, NumbersBeyondDoubleAreRejected) {
  std::string text = format_annotation(fixtures::annotation()).value();
  const std::string needle = "\"edit_seconds\": 42.5";
  const auto at = text.find(needle);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, needle.size(), "\"edit_seconds\": 1e999");
  auto r = parse_annotation(text, "huge.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("huge.json"), std::string::npos);
}

TEST(Annotation, WriterRefusesNaN) {
  Annotation a = fixtures::annotation();
  a.faces[0].landmarks(2, 1) = std::nan("");
  auto t = format_annotation(a);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().field(), "faces[0].landmarks[2][1]");
}

// ---- dataset ----------------------------------------------------------------------------------

TEST(Dataset, RoundTripAndGroupsStayWhole) {
  testing::ScratchDir dir;
  const DatasetManifest d = fixtures::dataset();
  ASSERT_TRUE(write_dataset(dir / "tiny.dataset.json", d));
  auto back = read_dataset(dir / "tiny.dataset.json");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, d);
  EXPECT_EQ(back->items_in(Split::kTest).size(), 2u);  // both frames of clip 001
}

TEST(Dataset, SplitByGroupNeverSplitsAClip) {
  std::vector<DatasetItem> items;
  for (int clip = 0; clip < 20; ++clip) {
    for (int frame = 0; frame < 5; ++frame) {
      items.push_back({"c" + std::to_string(clip) + "_" + std::to_string(frame) + ".jpg", "x.pts", 0, "clip" + std::to_string(clip)});
    }
  }
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto split = split_by_group(items, 0.25, seed);
    EXPECT_EQ(split.size(), 20u);
    int test = 0;
    for (const auto& [g, s] : split) test += s == Split::kTest;
    EXPECT_EQ(test, 5);
    DatasetManifest d{"clips", "ibug68", items, split};
    EXPECT_TRUE(validate(d));
  }
  EXPECT_EQ(split_by_group(items, 0.25, 7), split_by_group(items, 0.25, 7));  // deterministic
  EXPECT_NE(split_by_group(items, 0.25, 7), split_by_group(items, 0.25, 8));
}

TEST(Dataset, Malformed) {
  const std::string good = format_dataset(fixtures::dataset()).value();
  auto parse = [](const std::string& t, const std::string& s) { return parse_dataset(t, s); };
  expect_rejected(
      good, [](json& j) { j["split"]["train"].push_back("300vw/001"); }, parse, "split.test[0]");  // a clip in both
  expect_rejected(
      good, [](json& j) { j["split"]["test"] = json::array(); }, parse, "items[1].group");  // unassigned group
  expect_rejected(
      good, [](json& j) { j["split"]["test"].push_back("ghost"); }, parse, "split.test");  // group with no items
  expect_rejected(
      good, [](json& j) { j["items"][2]["image"] = "300vw/001_000006.jpg"; }, parse, "items[2]");  // listed twice
  expect_rejected(
      good, [](json& j) { j["items"][0].erase("annotation"); }, parse, "items[0].annotation");
  expect_rejected(
      good, [](json& j) { j["version"] = "1"; }, parse, "version", ErrorKind::kInvalid);
}

// ---- names ------------------------------------------------------------------------------------

TEST(Names, BlendshapeSidesAndMirrors) {
  EXPECT_EQ(mirror_blendshape_name("AU12_L"), "AU12_R");
  EXPECT_EQ(mirror_blendshape_name("AU12_R"), "AU12_L");
  EXPECT_EQ(mirror_blendshape_name("AU26"), "AU26");
  EXPECT_EQ(blendshape_side("AU43_L"), Side::kLeft);
  EXPECT_EQ(blendshape_side("_L"), Side::kNone);
  EXPECT_TRUE(is_valid_blendshape_name("jaw_open"));
  EXPECT_FALSE(is_valid_blendshape_name("1jaw"));
  EXPECT_FALSE(is_valid_blendshape_name("jaw open"));
  EXPECT_TRUE(is_valid_channel_name("user_1-a"));
  EXPECT_FALSE(is_valid_channel_name("a.b"));
  EXPECT_FALSE(is_valid_channel_name(std::string(65, 'a')));
  EXPECT_TRUE(is_valid_id("avateer-default.v1"));
  EXPECT_FALSE(is_valid_id(".hidden"));
}

}  // namespace
}  // namespace avateer::schema
