// avateer-template generate / inspect / preview argument checks, run as a user runs them: the
// real binary, its exit status, stdout and stderr. No GL: preview fails before any context here.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "run_program.h"
#include "testing.h"

namespace avateer::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

ProgramRun avateer_template(const std::vector<std::string>& args, const ScratchDir& dir) {
  return run_program(AVATEER_TEMPLATE_BIN, args, dir.path());
}

bool contains(const json& list, const std::string& name) { return std::find(list.begin(), list.end(), json(name)) != list.end(); }

// The figures every generated default template must show (DESIGN: 500+ landmarks, exact mirror
// symmetry, the four blendshape groups).
void expect_default_template_figures(const json& j) {
  ASSERT_TRUE(j.is_object());
  EXPECT_GE(j.at("vertices").get<int>(), 500);
  EXPECT_GE(j.at("symmetric_pairs_ratio").get<double>(), 0.99);
  EXPECT_LE(j.at("symmetric_pairs_ratio").get<double>(), 1.0);
  EXPECT_GE(j.at("symmetry_residual").get<double>(), 0.0);
  EXPECT_LT(j.at("symmetry_residual").get<double>(), 0.01);
  const json& b = j.at("blendshapes");
  EXPECT_GE(b.at("anthropometric").size(), 12u);
  EXPECT_GE(b.at("expression").size(), 20u);
  for (const char* name : {"AU12_L", "AU12_R", "AU45_L", "AU45_R", "AU26"}) {
    EXPECT_TRUE(contains(b.at("expression"), name)) << name << " missing from " << b.at("expression").dump();
  }
  EXPECT_FALSE(b.at("fap").empty());
  EXPECT_TRUE(contains(b.at("caricature"), "caricature")) << b.at("caricature").dump();
  EXPECT_TRUE(j.at("ibug68").get<bool>());
  EXPECT_TRUE(j.at("chin_anchor").is_number_integer());
}

TEST(TemplateCli, GenerateWritesMeshAndManifestThatInspectReads) {
  ScratchDir dir;
  const fs::path glb = dir / "face.glb", manifest = dir / "face.manifest.json";
  const ProgramRun gen = avateer_template({"generate", glb.string()}, dir);
  ASSERT_EQ(describe(gen), "exited with 0") << gen.err;
  EXPECT_TRUE(fs::is_regular_file(glb));
  EXPECT_TRUE(fs::is_regular_file(manifest));
  EXPECT_NE(gen.out.find(glb.string()), std::string::npos) << gen.out;

  json from_glb, from_manifest;
  for (const fs::path& p : {glb, manifest}) {
    SCOPED_TRACE(p.string());
    const ProgramRun ins = avateer_template({"inspect", p.string(), "--json"}, dir);
    ASSERT_EQ(describe(ins), "exited with 0") << ins.err;
    EXPECT_EQ(ins.err, "");
    json j = json::parse(ins.out, nullptr, /*allow_exceptions=*/false);
    ASSERT_FALSE(j.is_discarded()) << "not JSON: " << ins.out;
    expect_default_template_figures(j);
    (p == glb ? from_glb : from_manifest) = std::move(j);
  }
  // The mesh alone finds the manifest beside it: both describe the same template.
  EXPECT_EQ(from_glb, from_manifest);
}

TEST(TemplateCli, InspectWithoutJsonPrintsTheSameFigures) {
  ScratchDir dir;
  const fs::path glb = dir / "face.glb";
  ASSERT_EQ(describe(avateer_template({"generate", glb.string()}, dir)), "exited with 0");
  const ProgramRun ins = avateer_template({"inspect", glb.string()}, dir);
  ASSERT_EQ(describe(ins), "exited with 0") << ins.err;
  for (const char* text : {"1386 vertices", "paired (100%)", "expression (30):", "AU12_L", "caricature (1):"}) {
    EXPECT_NE(ins.out.find(text), std::string::npos) << "\"" << text << "\" not in:\n" << ins.out;
  }
}

// Regression: a mesh with no mirror pairs reported "symmetry_residual": 0 (perfect symmetry); it
// has no residual, so JSON null and "n/a".
TEST(TemplateCli, InspectGivesNoResidualWithoutPairs) {
  ScratchDir dir;
  const fs::path obj = dir / "lopsided.obj";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0.3 2 0\nv 0.1 0.2 3\nf 1 2 3\nf 1 2 4\nf 2 3 4\n";
  const ProgramRun ins = avateer_template({"inspect", obj.string(), "--json"}, dir);
  ASSERT_EQ(describe(ins), "exited with 0") << ins.err;
  const json j = json::parse(ins.out, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(j.is_object()) << ins.out;
  EXPECT_EQ(j.at("vertices"), 4);
  EXPECT_EQ(j.at("symmetric_pairs_ratio"), 0.0);
  EXPECT_TRUE(j.at("symmetry_residual").is_null()) << j.at("symmetry_residual");
  const ProgramRun text = avateer_template({"inspect", obj.string()}, dir);
  EXPECT_NE(text.out.find("0 of 4 vertices paired (0%), residual n/a"), std::string::npos) << text.out;
}

// A failed run: ended by exit() with a non-zero status (not by a signal), stderr names `file`,
// stdout has no JSON.
void expect_clean_failure(const ProgramRun& run, const std::string& file) {
  ASSERT_TRUE(run.started);
  ASSERT_TRUE(run.exited) << describe(run) << "\n" << run.err;
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.err.find(file), std::string::npos) << "stderr does not name " << file << ":\n" << run.err;
  EXPECT_EQ(run.out.find('{'), std::string::npos) << run.out;
}

TEST(TemplateCli, InspectRejectsBadInputsNamingTheFile) {
  ScratchDir dir;
  const fs::path glb = dir / "face.glb";
  ASSERT_EQ(describe(avateer_template({"generate", glb.string()}, dir)), "exited with 0");
  std::string bytes;
  {
    std::ifstream in(glb, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 100u);
  const fs::path truncated = dir / "truncated.glb", empty = dir / "empty.glb", garbage = dir / "garbage.manifest.json",
                 not_manifest = dir / "other.manifest.json", missing = dir / "missing.glb";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, 100);
  std::ofstream(empty, std::ios::binary) << "";
  std::ofstream(garbage, std::ios::binary) << "{\"format\": \"avateer.template\", \"vertices\": [1, 2,\n\x01\x02 not json";
  std::ofstream(not_manifest, std::ios::binary) << "{\"hello\": 1}";

  for (const fs::path& p : {missing, truncated, empty, garbage, not_manifest}) {
    SCOPED_TRACE(p.filename().string());
    expect_clean_failure(avateer_template({"inspect", p.string(), "--json"}, dir), p.string());
  }
  // A manifest paired with a missing mesh names the mesh.
  const fs::path manifest = dir / "face.manifest.json";
  expect_clean_failure(avateer_template({"inspect", manifest.string(), "--mesh", missing.string()}, dir), missing.string());
}

TEST(TemplateCli, PreviewRejectsBadArgumentsBeforeRendering) {
  ScratchDir dir;
  const fs::path glb = dir / "face.glb", png = dir / "out.png";
  ASSERT_EQ(describe(avateer_template({"generate", glb.string()}, dir)), "exited with 0");
  struct Case {
    std::vector<std::string> extra;
    std::string named;  // what stderr must mention
  };
  for (const Case& c : {Case{{"--weights", "NO_SUCH_SHAPE=1"}, "NO_SUCH_SHAPE"}, Case{{"--weights", "AU12_L"}, "AU12_L"},
                        Case{{"--weights", "AU12_L=abc"}, "AU12_L=abc"}, Case{{"--pose", "10,20"}, "10,20"}, Case{{"--size", "8"}, "size"}}) {
    std::vector<std::string> args = {"preview", glb.string(), png.string()};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    SCOPED_TRACE(c.extra.back());
    const ProgramRun run = avateer_template(args, dir);
    ASSERT_TRUE(run.exited) << describe(run);
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.err.find(c.named), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(png));
  }
  expect_clean_failure(avateer_template({"preview", (dir / "missing.glb").string(), png.string()}, dir), (dir / "missing.glb").string());
  EXPECT_FALSE(fs::exists(png));
}

}  // namespace
}  // namespace avateer::testing
