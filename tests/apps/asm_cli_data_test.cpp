// avateer-train, avateer-fit and avateer-eval run as a user runs them, on real photos: a model
// trained on a few faces68 photos (with flips), fitted to them and to a photo without a face,
// evaluated with --json; and bad inputs.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "avateer/data_schema/ibug_pts.h"
#include "run_program.h"
#include "testing.h"

namespace avateer::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The six LFPW photos of faces68, copied (links) into a scratch folder so that outputs stay there.
fs::path lfpw_copy(const fs::path& lfpw, const ScratchDir& dir) {
  const fs::path out = dir / "lfpw";
  fs::create_directories(out);
  for (const auto& e : fs::directory_iterator(lfpw)) fs::create_symlink(e.path(), out / e.path().filename());
  return out;
}

TEST(AsmCliData, TrainFitAndEvaluateOnRealPhotos) {
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  ScratchDir dir;
  const fs::path data = lfpw_copy(lfpw, dir);
  const fs::path model = dir / "lfpw.avtm", report = dir / "report.json";
  const ProgramRun train =
      run_program(AVATEER_TRAIN_BIN, {"--out", model.string(), "--flip", "--seed", "3", "--report", report.string(), data.string()}, dir.path());
  ASSERT_EQ(describe(train), "exited with 0") << train.err;
  ASSERT_TRUE(fs::is_regular_file(model));
  const json r = json::parse(std::ifstream(report), nullptr, false);
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r.value("faces", 0), 6);
  EXPECT_EQ(r.value("landmarks", 0), 68);
  EXPECT_TRUE(r.value("flip", false));

  // Training is deterministic given the seed: the same bytes again.
  const fs::path again = dir / "again.avtm";
  ASSERT_EQ(describe(run_program(AVATEER_TRAIN_BIN, {"--out", again.string(), "--flip", "--seed", "3", data.string()}, dir.path())), "exited with 0");
  std::ifstream a(model, std::ios::binary), b(again, std::ios::binary);
  EXPECT_TRUE(std::equal(std::istreambuf_iterator<char>(a), {}, std::istreambuf_iterator<char>(b))) << "same seed, same model file";

  // Fit: the training photos themselves, and a blank image (no face).
  const fs::path blank = dir / "blank.png";
  cv::imwrite(blank.string(), cv::Mat(200, 200, CV_8UC3, cv::Scalar(128, 128, 128)));
  const fs::path out = dir / "fitted";
  const ProgramRun fit =
      run_program(AVATEER_FIT_BIN,
                  {"--model", model.string(), "--out", out.string(), "--overlay", (data / "image_0001.png").string(), blank.string()}, dir.path());
  ASSERT_EQ(describe(fit), "exited with 0") << fit.err;
  EXPECT_NE(fit.err.find("blank.png"), std::string::npos) << "a line on stderr for the image without a face: " << fit.err;
  EXPECT_FALSE(fs::exists(out / "blank.pts"));
  ASSERT_TRUE(fs::exists(out / "image_0001.pts")) << fit.out << fit.err;
  EXPECT_TRUE(fs::exists(out / "image_0001_overlay.png"));
  auto fitted = schema::read_pts(out / "image_0001.pts");
  auto truth = schema::read_pts(data / "image_0001.pts");
  ASSERT_TRUE(fitted && truth);
  const double iod = (truth->row(36) - truth->row(45)).norm();
  const double nme = ((*fitted - *truth).rowwise().norm().mean()) / iod;
  EXPECT_LT(nme, 0.08) << "a photo the model trained on";

  // Evaluate: the JSON keys of the issue.
  const ProgramRun eval =
      run_program(AVATEER_EVAL_BIN, {"--model", model.string(), "--json", "--ced", (dir / "ced.png").string(), data.string()}, dir.path());
  ASSERT_EQ(describe(eval), "exited with 0") << eval.err;
  const json e = json::parse(eval.out, nullptr, false);
  ASSERT_TRUE(e.is_object()) << eval.out;
  for (const char* k : {"n", "found", "mean_nme", "median_nme", "fail8", "fail10", "auc8", "groups"}) EXPECT_TRUE(e.contains(k)) << k;
  EXPECT_EQ(e.value("n", 0), 6);
  EXPECT_TRUE(fs::exists(dir / "ced.png"));
}

TEST(AsmCliData, BadInputsAreClearErrors) {
  ScratchDir dir;
  const fs::path junk = dir / "junk.avtm";
  std::ofstream(junk) << "not a model";
  const ProgramRun fit = run_program(AVATEER_FIT_BIN, {"--model", junk.string(), "--out", (dir / "o").string(), "x.png"}, dir.path());
  EXPECT_TRUE(fit.exited);
  EXPECT_NE(fit.status, 0);
  EXPECT_NE(fit.err.find("junk.avtm"), std::string::npos) << fit.err;
  const ProgramRun train = run_program(AVATEER_TRAIN_BIN, {"--out", (dir / "m.avtm").string(), (dir / "nowhere").string()}, dir.path());
  EXPECT_TRUE(train.exited);
  EXPECT_NE(train.status, 0);
  EXPECT_NE(train.err.find("nowhere"), std::string::npos) << train.err;
  const ProgramRun eval = run_program(AVATEER_EVAL_BIN, {"--model", junk.string(), dir.path().string()}, dir.path());
  EXPECT_TRUE(eval.exited);
  EXPECT_NE(eval.status, 0);
}

}  // namespace
}  // namespace avateer::testing
