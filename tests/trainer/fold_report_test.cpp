// The per-face evaluation file (trainer/fold_report.h): written and read back, and bad files
// refused naming the field.
#include <gtest/gtest.h>

#include <cmath>

#include "avateer/trainer/fold_report.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

RunReport example() {
  RunReport r;
  r.landmarker = "avateer ASM, 5-fold";
  r.folds = 5;
  r.seed = 7;
  r.crops_csv = {"faces68-large/crops.csv"};
  FaceError e;
  e.nme = 3.25;
  r.faces.push_back({"afw/1_1.jpg", "afw/1", 0, e, 0});
  r.faces.push_back({"afw/2_1.jpg", "afw/2", 3, std::nullopt, 2});
  return r;
}

TEST(FoldReport, RoundTrips) {
  const RunReport r = example();
  auto back = parse_run_json(format_run_json(r), "test.json");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back->landmarker, r.landmarker);
  EXPECT_EQ(back->folds, 5);
  EXPECT_EQ(back->seed, 7u);
  ASSERT_EQ(back->faces.size(), 2u);
  EXPECT_EQ(back->faces[0].image, "afw/1_1.jpg");
  EXPECT_EQ(back->faces[0].fold, 0);
  ASSERT_TRUE(back->faces[0].outcome);
  EXPECT_EQ(back->faces[0].outcome->nme, 3.25);
  EXPECT_TRUE(std::isnan(back->faces[0].outcome->region_nme[0]));
  EXPECT_FALSE(back->faces[1].outcome);
  EXPECT_EQ(back->faces[1].face, 2);
  EXPECT_EQ(back->summary.n, 2);
  EXPECT_EQ(back->summary.found, 1);
  EXPECT_EQ(back->summary.mean_nme, 3.25);
  // A file: written atomically, read back.
  avateer::testing::ScratchDir dir;
  ASSERT_TRUE(write_run_json(dir / "r.json", r));
  auto file = read_run_json(dir / "r.json");
  ASSERT_TRUE(file) << file.error().message();
  EXPECT_EQ(file->faces.size(), 2u);
  auto missing = read_run_json(dir / "none.json");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("none.json"), std::string::npos);
}

TEST(FoldReport, BadFilesNameTheField) {
  struct Case {
    std::string text, field;
    ErrorKind kind;
  };
  const std::vector<Case> cases = {
      {"not json", "file", ErrorKind::kParse},
      {"[1, 2]", "file", ErrorKind::kInvalid},
      {R"({"format": "other", "version": 1, "faces": []})", "format", ErrorKind::kVersion},
      {R"({"format": "avateer.eval_faces", "version": 2, "faces": []})", "version", ErrorKind::kVersion},
      {R"({"format": "avateer.eval_faces", "version": 1})", "faces", ErrorKind::kInvalid},
      {R"({"format": "avateer.eval_faces", "version": 1, "faces": [{"found": true, "nme": 1}]})", "faces[0].image", ErrorKind::kInvalid},
      {R"({"format": "avateer.eval_faces", "version": 1, "faces": [{"image": "a", "found": true}]})", "faces[0].nme", ErrorKind::kInvalid},
      {R"({"format": "avateer.eval_faces", "version": 1, "faces": [{"image": "a", "found": true, "nme": -2}]})", "faces[0].nme", ErrorKind::kInvalid},
      {R"({"format": "avateer.eval_faces", "version": 1, "faces": [{"image": "a", "found": false, "nme": 2}]})", "faces[0].nme", ErrorKind::kInvalid},
      {R"({"format": "avateer.eval_faces", "version": 1, "faces": [{"image": "a", "found": 1}]})", "faces[0].found", ErrorKind::kInvalid},
      {R"({"format": "avateer.eval_faces", "version": 1, "faces": [{"image": "a", "fold": -3, "found": false}]})", "faces[0].fold",
       ErrorKind::kInvalid},
      {R"({"format": "avateer.eval_faces", "version": 1, "seed": 1.5, "faces": []})", "seed", ErrorKind::kInvalid},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    auto r = parse_run_json(c.text, "bad.json");
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().kind(), c.kind);
    EXPECT_EQ(r.error().field(), c.field);
    EXPECT_NE(r.error().message().find("bad.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace avateer::trainer
