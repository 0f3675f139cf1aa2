// avateer-template inspect over the MediaPipe canonical face (shared data): the OBJ alone
// (manifest derived, symmetry computed) and with the shipped manifest (semantic groups).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "run_program.h"
#include "testing.h"

namespace avateer::testing {
namespace {

using nlohmann::json;

json inspect(const std::vector<std::string>& args, const ScratchDir& dir) {
  std::vector<std::string> all = {"inspect", "--json"};
  all.insert(all.end(), args.begin(), args.end());
  const ProgramRun run = run_program(AVATEER_TEMPLATE_BIN, all, dir.path());
  EXPECT_EQ(describe(run), "exited with 0") << run.err;
  json j = json::parse(run.out, nullptr, /*allow_exceptions=*/false);
  EXPECT_TRUE(j.is_object()) << "not a JSON object: " << run.out;
  return j.is_object() ? j : json::object();
}

TEST(TemplateCliData, MediapipeObjAloneIsSymmetric) {
  AVATEER_REQUIRE_DATA(obj, "templates/mediapipe_canonical/canonical_face_model.obj");
  ScratchDir dir;
  const json j = inspect({obj.string()}, dir);
  EXPECT_EQ(j.value("vertices", -1), 468);
  EXPECT_EQ(j.value("triangles", -1), 898);
  EXPECT_GE(j.value("symmetric_pairs_ratio", 0.0), 0.99);
  ASSERT_TRUE(j.contains("symmetry_residual") && j["symmetry_residual"].is_number()) << j.dump();
  EXPECT_LT(j["symmetry_residual"].get<double>(), 0.01);
}

TEST(TemplateCliData, MediapipeWithShippedManifestHasItsGroups) {
  AVATEER_REQUIRE_DATA(obj, "templates/mediapipe_canonical/canonical_face_model.obj");
  const auto manifest = source_root() / "blendshapes/templates/mediapipe_canonical.manifest.json";
  ASSERT_TRUE(std::filesystem::is_regular_file(manifest)) << manifest;
  ScratchDir dir;
  const json j = inspect({manifest.string(), "--mesh", obj.string()}, dir);
  EXPECT_EQ(j.value("vertices", -1), 468);
  EXPECT_GE(j.value("symmetric_pairs_ratio", 0.0), 0.99);
  ASSERT_TRUE(j.contains("groups")) << j.dump();
  EXPECT_EQ(j["groups"].size(), 18u) << j["groups"].dump();
  for (const char* g : {"left_eye", "right_eye", "mouth", "nose", "jaw"}) EXPECT_TRUE(j["groups"].contains(g)) << g;
  EXPECT_EQ(j.value("units", ""), "cm");
  EXPECT_TRUE(j.value("ibug68", false));
  EXPECT_TRUE(j["chin_anchor"].is_number_integer());
}

// A user's own mesh with its groups becomes a full template: generate --from adds the shape set.
TEST(TemplateCliData, GenerateFromMediapipeAddsTheShapeSet) {
  AVATEER_REQUIRE_DATA(obj, "templates/mediapipe_canonical/canonical_face_model.obj");
  const auto manifest = source_root() / "blendshapes/templates/mediapipe_canonical.manifest.json";
  ScratchDir dir;
  const auto glb = dir / "mediapipe.glb";
  const ProgramRun run =
      run_program(AVATEER_TEMPLATE_BIN, {"generate", glb.string(), "--from", manifest.string(), "--mesh", obj.string()}, dir.path());
  ASSERT_EQ(describe(run), "exited with 0") << run.err;
  const json j = inspect({glb.string()}, dir);
  EXPECT_EQ(j.value("vertices", -1), 468);
  EXPECT_EQ(j["groups"].size(), 18u) << j["groups"].dump();
  EXPECT_GE(j["blendshapes"]["anthropometric"].size(), 12u);
  EXPECT_GE(j["blendshapes"]["expression"].size(), 20u);
  EXPECT_GE(j["blendshapes"]["fap"].size(), 1u);
  EXPECT_EQ(j["blendshapes"]["caricature"].size(), 1u);

  // The derived OBJ manifest has no groups to shape: a clear error naming the file.
  const ProgramRun bare = run_program(AVATEER_TEMPLATE_BIN, {"generate", (dir / "bare.glb").string(), "--from", obj.string()}, dir.path());
  EXPECT_TRUE(bare.exited);
  EXPECT_EQ(bare.status, 1);
  EXPECT_NE(bare.err.find("canonical_face_model.obj"), std::string::npos) << bare.err;
  EXPECT_NE(bare.err.find("groups."), std::string::npos) << bare.err;
}

}  // namespace
}  // namespace avateer::testing
