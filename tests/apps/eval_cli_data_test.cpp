// avateer-eval run as a user runs it on a few real crops of ../shared/data/faces68-large copied
// into a scratch folder with their crops.csv rows, plus broken files: --data, bad input counted by
// name while the run goes on, and --faces-json with the dataset's one fold assignment (the one
// bench_dlib_peer uses: trainer::assign_face_folds).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "avateer/trainer/training_data.h"
#include "run_program.h"
#include "testing.h"

namespace avateer::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(EvalCliData, FoldsOfASubsetWithBadInputAndPerFaceJson) {
  AVATEER_REQUIRE_DATA(root, "faces68-large");
  ScratchDir dir;
  const fs::path data = dir / "subset";
  fs::create_directories(data / "helen_train");
  // Six crops, two of them of one Flickr photo (100040721_1 and _2).
  const std::vector<std::string> stems = {"100032540_1", "100040721_1", "100040721_2", "1002681492_1", "1004467229_1", "100466187_1"};
  std::ifstream csv_in(root / "crops.csv");
  std::string header, line, csv;
  std::getline(csv_in, header);
  csv = header + "\n";
  while (std::getline(csv_in, line)) {
    for (const std::string& s : stems) {
      if (line.starts_with("helen_train," + s + ",")) csv += line + "\n";
    }
  }
  std::ofstream(data / "crops.csv") << csv;
  for (const std::string& s : stems) {
    for (const char* ext : {".jpg", ".pts"}) fs::copy_file(root / "helen_train" / (s + ext), data / "helen_train" / (s + ext));
  }
  std::ofstream(data / "helen_train/cut.pts") << "version: 1\nn_points: 68\n{\n1 2\n";
  fs::copy_file(root / "helen_train/100032540_1.jpg", data / "helen_train/cut.jpg");
  std::ofstream(data / "helen_train/garbage.jpg") << "junk";
  fs::copy_file(root / "helen_train/100032540_1.pts", data / "helen_train/garbage.pts");

  const fs::path faces_json = dir / "faces.json";
  const ProgramRun eval = run_program(
      AVATEER_EVAL_BIN,
      {"--folds", "2", "--data", data.string(), "--faces-json", faces_json.string(), "--ced", (dir / "ced.png").string(), "--label", "six crops"},
      dir.path());
  ASSERT_EQ(describe(eval), "exited with 0") << eval.err;
  EXPECT_NE(eval.err.find("2 files or faces left out"), std::string::npos) << eval.err;
  EXPECT_NE(eval.err.find("cut.pts"), std::string::npos) << eval.err;
  EXPECT_NE(eval.err.find("garbage.jpg"), std::string::npos) << eval.err;
  EXPECT_NE(eval.err.find("6 grouped by source photo"), std::string::npos) << eval.err;
  EXPECT_NE(eval.out.find("n 6,"), std::string::npos) << eval.out;

  const json j = json::parse(std::ifstream(faces_json), nullptr, false);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["format"], "avateer.eval_faces");
  EXPECT_EQ(j["landmarker"], "six crops");
  EXPECT_EQ(j["folds"], 2);
  ASSERT_EQ(j["faces"].size(), 6u);
  ASSERT_EQ(j["fold_summaries"].size(), 2u);
  EXPECT_EQ(j["summary"]["n"], 6);
  std::map<std::string, int> fold_of;
  for (const json& f : j["faces"]) {
    fold_of[f["image"].get<std::string>()] = f["fold"].get<int>();
    EXPECT_EQ(f["found"].get<bool>(), !f["nme"].is_null());
  }
  EXPECT_EQ(fold_of.at("helen_train/100040721_1.jpg"), fold_of.at("helen_train/100040721_2.jpg")) << "one source photo, one fold";

  // The same folds as the library's assignment of the same data (what bench_dlib_peer calls).
  auto loaded = trainer::load_labelled_data({data});
  ASSERT_TRUE(loaded) << loaded.error().message();
  auto plan = trainer::assign_face_folds(loaded->faces, 2, 1);
  ASSERT_TRUE(plan) << plan.error().message();
  for (std::size_t i = 0; i < plan->name.size(); ++i) EXPECT_EQ(fold_of.at(plan->name[i]), plan->fold[i]) << plan->name[i];

  // --plot reads the run back: its own name, or --label's in order; a broken file is named.
  const fs::path plot = dir / "plot.png";
  const ProgramRun own = run_program(AVATEER_EVAL_BIN, {"--plot", faces_json.string(), "--ced", plot.string()}, dir.path());
  ASSERT_EQ(describe(own), "exited with 0") << own.err;
  EXPECT_NE(own.out.find("six crops: n 6,"), std::string::npos) << own.out;
  EXPECT_TRUE(fs::file_size(plot) > 0);
  const ProgramRun renamed =
      run_program(AVATEER_EVAL_BIN,
                  {"--plot", faces_json.string(), faces_json.string(), "--label", "first", "--label", "second", "--ced", plot.string()}, dir.path());
  ASSERT_EQ(describe(renamed), "exited with 0") << renamed.err;
  EXPECT_NE(renamed.out.find("first: n 6,"), std::string::npos) << renamed.out;
  EXPECT_NE(renamed.out.find("second: n 6,"), std::string::npos) << renamed.out;
  std::ofstream(dir / "broken.json") << "{\"format\": \"avateer.eval_faces\", \"version\": 1, \"faces\": 3}";
  const ProgramRun broken = run_program(AVATEER_EVAL_BIN, {"--plot", (dir / "broken.json").string(), "--ced", plot.string()}, dir.path());
  EXPECT_NE(describe(broken), "exited with 0");
  EXPECT_NE(broken.err.find("broken.json"), std::string::npos) << broken.err;
}

}  // namespace
}  // namespace avateer::testing
