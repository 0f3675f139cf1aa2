// trainer/evaluation.h: NME, the summary (hand-computed values), JSON, the CED plot, and the
// cross-validation loop with stand-in landmarkers.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "avateer/trainer/evaluation.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

// A 68-point shape with the outer eye corners 36 and 45 exactly 100 px apart.
Eigen::MatrixX2d truth_shape(double x0 = 0) {
  Eigen::MatrixX2d s(68, 2);
  for (int i = 0; i < 68; ++i) s.row(i) << x0 + 10 + i, 50 + (i % 7);
  s.row(36) << x0 + 100, 100;
  s.row(45) << x0 + 200, 100;
  return s;
}

// A found face whose NME is `nme` (every point moved by the same distance).
FaceOutcome face_with(double nme) {
  const Eigen::MatrixX2d t = truth_shape();
  Eigen::MatrixX2d s = t;
  s.col(0).array() += nme;  // nme px of 100 px inter-ocular = nme %
  return face_error(s, t).value();
}

TEST(Evaluation, NmeIsMeanPointErrorOverInterOcular) {
  const Eigen::MatrixX2d t = truth_shape();
  Eigen::MatrixX2d s = t;
  s.rowwise() += Eigen::RowVector2d(3, 4);  // 5 px everywhere, inter-ocular 100 px
  auto e = face_error(s, t);
  ASSERT_TRUE(e) << e.error().message();
  EXPECT_NEAR(e->nme, 5.0, 1e-12);
  for (double r : e->region_nme) EXPECT_NEAR(r, 5.0, 1e-12);

  // Only the 17 jaw points off by 10 px: NME 17 * 10 / 68 = 2.5 %, the jaw 10 %, the rest 0.
  Eigen::MatrixX2d jaw = t;
  jaw.topRows(17).rowwise() += Eigen::RowVector2d(6, 8);
  e = face_error(jaw, t);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->nme, 2.5, 1e-12);
  EXPECT_NEAR(e->region_nme[0], 10.0, 1e-12);
  for (int r = 1; r < kIbug68RegionCount; ++r) EXPECT_EQ(e->region_nme[static_cast<std::size_t>(r)], 0.0);

  // The eye-corner distance of the ground truth, not of the shape, is the denominator.
  Eigen::MatrixX2d wide = t;
  wide.row(45) << 300, 100;  // 100 px error at one point: 100 / 68 %
  EXPECT_NEAR(face_error(wide, t)->nme, 100.0 / 68.0, 1e-12);
}

TEST(Evaluation, FaceErrorRefusesBadInput) {
  const Eigen::MatrixX2d t = truth_shape();
  auto e = face_error(Eigen::MatrixX2d::Zero(5, 2), t);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().field(), "shape");
  EXPECT_NE(e.error().what().find("5 x 2"), std::string::npos);
  Eigen::MatrixX2d nan = t;
  nan(3, 1) = std::nan("");
  EXPECT_FALSE(face_error(nan, t));
  EXPECT_FALSE(face_error(t, nan));
  Eigen::MatrixX2d same = t;
  same.row(45) = same.row(36);
  e = face_error(t, same);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what().find("36 and 45"), std::string::npos) << e.error().message();
}

TEST(Evaluation, SummaryOfThreeFacesAndAMiss) {
  // NMEs 2, 4, 10 and one miss, n = 4:
  //   mean 16 / 3, median 4; fail8 = (10, miss) / 4 = 50; fail10 = (miss) / 4 = 25 (10 is not > 10);
  //   auc8 = 100 / 4 * ((8 - 2) / 8 + (8 - 4) / 8 + 0 + 0) = 31.25.
  const EvaluationSummary s = summarize({face_with(2), face_with(4), std::nullopt, face_with(10)});
  EXPECT_EQ(s.n, 4);
  EXPECT_EQ(s.found, 3);
  EXPECT_NEAR(s.mean_nme, 16.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.median_nme, 4.0, 1e-12);
  EXPECT_NEAR(s.fail8, 50.0, 1e-12);
  EXPECT_NEAR(s.fail10, 25.0, 1e-12);
  EXPECT_NEAR(s.auc8, 31.25, 1e-12);
  for (double r : s.regions) EXPECT_NEAR(r, 16.0 / 3.0, 1e-12);
  EXPECT_NE(s.report().find("found 3"), std::string::npos) << s.report();
  EXPECT_NE(s.report().find("AUC8 31.25"), std::string::npos) << s.report();
}

TEST(Evaluation, MedianOfAnEvenCountAndTheThresholdItself) {
  const EvaluationSummary s = summarize({face_with(12), face_with(2), face_with(8), face_with(4)});
  EXPECT_NEAR(s.median_nme, 6.0, 1e-12);  // (4 + 8) / 2
  EXPECT_NEAR(s.fail8, 25.0, 1e-12);      // only 12: exactly 8 is not a failure
  EXPECT_NEAR(s.fail10, 25.0, 1e-12);
  EXPECT_NEAR(s.auc8, 100.0 / 4 * (6.0 / 8 + 4.0 / 8), 1e-12);
  // A perfect landmarker scores AUC 100; all missed scores 0 with no mean.
  EXPECT_NEAR(summarize({face_with(0), face_with(0)}).auc8, 100.0, 1e-12);
  const EvaluationSummary none = summarize({std::nullopt, std::nullopt});
  EXPECT_EQ(none.found, 0);
  EXPECT_TRUE(std::isnan(none.mean_nme));
  EXPECT_TRUE(std::isnan(none.median_nme));
  EXPECT_EQ(none.fail8, 100.0);
  EXPECT_EQ(none.auc8, 0.0);
  const EvaluationSummary empty = summarize({});
  EXPECT_EQ(empty.n, 0);
  EXPECT_EQ(empty.fail8, 0.0);
}

TEST(Evaluation, AucIsTheExactAreaUnderTheCed) {
  // Integrate CED numerically on a fine grid and compare with the closed form.
  const std::vector<FaceOutcome> faces = {face_with(0.7), face_with(3.3), std::nullopt, face_with(7.9), face_with(9)};
  const CedCurve c = ced_curve("x", faces);
  const int steps = 800000;
  double area = 0;
  for (int i = 0; i < steps; ++i) area += ced_at(c, (i + 0.5) * 8.0 / steps) / steps;
  EXPECT_NEAR(summarize(faces).auc8, 100.0 * area, 1e-4);
  EXPECT_NEAR(ced_at(c, 3.3), 2.0 / 5.0, 1e-12);  // <= includes the face at 3.3
  EXPECT_NEAR(ced_at(c, 100), 4.0 / 5.0, 1e-12);  // the miss never counts
}

TEST(Evaluation, SummaryJson) {
  const EvaluationSummary s = summarize({face_with(2), face_with(4), std::nullopt, face_with(10)});
  const nlohmann::json j = nlohmann::json::parse(format_summary_json(s));
  EXPECT_EQ(j.at("n"), 4);
  EXPECT_EQ(j.at("found"), 3);
  EXPECT_NEAR(j.at("mean_nme").get<double>(), 16.0 / 3.0, 1e-12);
  EXPECT_NEAR(j.at("median_nme").get<double>(), 4.0, 1e-12);
  EXPECT_NEAR(j.at("fail8").get<double>(), 50.0, 1e-12);
  EXPECT_NEAR(j.at("fail10").get<double>(), 25.0, 1e-12);
  EXPECT_NEAR(j.at("auc8").get<double>(), 31.25, 1e-12);
  for (const char* g : {"jaw", "brows", "nose", "eyes", "mouth"}) EXPECT_TRUE(j.at("groups").contains(g)) << g;
  EXPECT_EQ(j.size(), 8u);
  const nlohmann::json none = nlohmann::json::parse(format_summary_json(summarize({std::nullopt})));
  EXPECT_TRUE(none.at("mean_nme").is_null());
  EXPECT_TRUE(none.at("groups").at("jaw").is_null());

  testing::ScratchDir dir;
  ASSERT_TRUE(write_summary_json(dir / "s.json", s));
  EXPECT_TRUE(std::filesystem::exists(dir / "s.json"));
  auto bad = write_summary_json(dir / "missing" / "s.json", s);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("s.json"), std::string::npos);
}

TEST(Evaluation, CedPngIsWrittenAtTheRequestedSize) {
  testing::ScratchDir dir;
  const std::vector<CedCurve> curves = {ced_curve("ours", {face_with(2), face_with(4), std::nullopt}),
                                        ced_curve("peer", {face_with(1), face_with(6), face_with(12)})};
  CedPlotOptions o;
  o.width = 500;
  o.height = 360;
  ASSERT_TRUE(write_ced_png(dir / "ced.png", curves, o));
  const cv::Mat img = cv::imread((dir / "ced.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 500);
  EXPECT_EQ(img.rows, 360);
  // Only the PNG is left in the folder (the temporary file was renamed).
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  // Both curve colours are drawn: blue (180, 119, 31) and red (40, 39, 214), BGR.
  auto has = [&](cv::Vec3b c) {
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x)
        if (img.at<cv::Vec3b>(y, x) == c) return true;
    return false;
  };
  EXPECT_TRUE(has(cv::Vec3b(180, 119, 31)));
  EXPECT_TRUE(has(cv::Vec3b(40, 39, 214)));

  auto bad = write_ced_png(dir / "no-such-folder" / "ced.png", curves);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().kind(), ErrorKind::kIo);
  EXPECT_NE(bad.error().message().find("ced.png"), std::string::npos) << bad.error().message();
}

// The legend's box goes to the corner of the axes the curves cross least: a curve that reaches 1
// by 0.5% rises through the top left, where the legend used to sit, so the box goes elsewhere.
TEST(Evaluation, CedLegendAvoidsTheCurves) {
  std::vector<FaceOutcome> steep, slow;
  for (int i = 0; i < 50; ++i) steep.push_back(face_with(0.1 + 0.008 * i));
  for (int i = 0; i < 50; ++i) slow.push_back(face_with(9.0 + 0.01 * i));
  auto img = draw_ced({ced_curve("a long legend label for the steep curve", steep), ced_curve("and the slow one", slow)});
  ASSERT_TRUE(img) << img.error().message();
  // The legend's frame is (160, 160, 160); inside the axes nothing else is (the anti-aliased tick
  // labels and title outside them may be).
  int frame_top_left = 0, frame_elsewhere = 0;
  for (int y = 0; y < img->rows; ++y)
    for (int x = 0; x < img->cols; ++x) {
      if (img.value().at<cv::Vec3b>(y, x) != cv::Vec3b(160, 160, 160)) continue;
      if (x < img->cols / 6 || y < img->rows / 8 || y > img->rows * 7 / 8) continue;  // outside the axes
      (x < img->cols / 2 && y < img->rows / 2 ? frame_top_left : frame_elsewhere) += 1;
    }
  EXPECT_GT(frame_elsewhere, 100) << "a legend is drawn";
  EXPECT_EQ(frame_top_left, 0) << "the steep curve rises in the top left: the legend goes elsewhere";
}

TEST(Evaluation, CedRefusesBadInput) {
  EXPECT_FALSE(draw_ced({}));
  EXPECT_FALSE(draw_ced({CedCurve{"empty", {}}}));
  EXPECT_FALSE(draw_ced({CedCurve{"nan", {std::nan("")}}}));
  EXPECT_FALSE(draw_ced(std::vector<CedCurve>(kCedMaxCurves + 1, CedCurve{"c", {1.0}})));
  CedPlotOptions o;
  o.max_nme = 0;
  EXPECT_FALSE(draw_ced({CedCurve{"c", {1.0}}}, o));
  o = {};
  o.width = 10;
  EXPECT_FALSE(draw_ced({CedCurve{"c", {1.0}}}, o));
  auto img = draw_ced({CedCurve{"c", {1.0, std::nullopt}}});
  ASSERT_TRUE(img);
  EXPECT_EQ(img->type(), CV_8UC3);
  EXPECT_EQ(img->size(), cv::Size(640, 480));
}

TEST(Evaluation, CrossValidationTrainsWithoutTheTestFold) {
  // 6 items in 3 folds. The stand-in model of fold f predicts the truth shifted by f + 1 px
  // (inter-ocular 100 px: NME f + 1 %), and misses item 4.
  std::vector<Eigen::MatrixX2d> truth;
  for (int i = 0; i < 6; ++i) truth.push_back(truth_shape(10.0 * i));
  const std::vector<int> folds = {0, 1, 2, 0, 1, 2};
  std::vector<int> trained_folds;
  TrainFold train = [&](const std::vector<int>& train_items, int fold) -> Result<Predictor> {
    trained_folds.push_back(fold);
    for (int i : train_items) EXPECT_NE(folds[static_cast<std::size_t>(i)], fold) << "test item " << i << " in training";
    EXPECT_EQ(train_items.size(), 4u);
    return Predictor([&truth, fold](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
      if (item == 4) return std::optional<Eigen::MatrixX2d>();
      Eigen::MatrixX2d s = truth[static_cast<std::size_t>(item)];
      s.col(0).array() += fold + 1;
      return std::optional<Eigen::MatrixX2d>(s);
    });
  };
  std::vector<int> done;
  auto cv = cross_validate(truth, folds, train, [&](int f, int k, const EvaluationSummary& s) {
    done.push_back(f);
    EXPECT_EQ(k, 3);
    EXPECT_EQ(s.n, 2);
  });
  ASSERT_TRUE(cv) << cv.error().message();
  EXPECT_EQ(trained_folds, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(done, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(cv->faces.size(), 6u);
  EXPECT_FALSE(cv->faces[4].has_value());
  EXPECT_FALSE(cv->shapes[4].has_value());
  for (int i : {0, 1, 2, 3, 5}) EXPECT_NEAR(cv->faces[static_cast<std::size_t>(i)]->nme, folds[static_cast<std::size_t>(i)] + 1.0, 1e-12);
  // NMEs 1 2 3 1 3 and a miss.
  EXPECT_EQ(cv->summary.found, 5);
  EXPECT_NEAR(cv->summary.mean_nme, 2.0, 1e-12);
  EXPECT_NEAR(cv->summary.fail8, 100.0 / 6, 1e-12);
  ASSERT_EQ(cv->fold_summaries.size(), 3u);
  EXPECT_EQ(cv->fold_summaries[1].found, 1);
}

TEST(Evaluation, CrossValidationPassesErrorsOnWithTheirPlace) {
  std::vector<Eigen::MatrixX2d> truth(4, truth_shape());
  TrainFold failing_predict = [](const std::vector<int>&, int) -> Result<Predictor> {
    return Predictor([](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
      if (item == 3) return Error(ErrorKind::kIo, "img3.jpg", "", "cannot read");
      return std::optional<Eigen::MatrixX2d>(Eigen::MatrixX2d::Zero(68, 2) + truth_shape());
    });
  };
  auto r = cross_validate(truth, {0, 0, 1, 1}, failing_predict);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().source(), "img3.jpg");
  EXPECT_EQ(r.error().field(), "fold[1].item[3]");

  TrainFold wrong_size = [](const std::vector<int>&, int) -> Result<Predictor> {
    return Predictor([](int) -> Result<std::optional<Eigen::MatrixX2d>> { return std::optional<Eigen::MatrixX2d>(Eigen::MatrixX2d::Zero(5, 2)); });
  };
  r = cross_validate(truth, {0, 0, 1, 1}, wrong_size);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field(), "fold[0].item[0].shape");

  TrainFold ok = [](const std::vector<int>&, int) -> Result<Predictor> {
    return Predictor([](int) -> Result<std::optional<Eigen::MatrixX2d>> { return std::optional<Eigen::MatrixX2d>(); });
  };
  EXPECT_FALSE(cross_validate(truth, {0, 0, 2, 2}, ok));  // fold 1 empty
  EXPECT_FALSE(cross_validate(truth, {0, 0, 0, 0}, ok));  // one fold
  EXPECT_FALSE(cross_validate(truth, {0, 1, 0}, ok));     // sizes differ
  EXPECT_FALSE(cross_validate(truth, {0, -1, 0, 1}, ok));
}

TEST(Evaluation, EvaluateItemsScoresOneLandmarker) {
  std::vector<Eigen::MatrixX2d> truth(3, truth_shape());
  Predictor p = [&](int item) -> Result<std::optional<Eigen::MatrixX2d>> {
    if (item == 1) return std::optional<Eigen::MatrixX2d>();
    Eigen::MatrixX2d s = truth[static_cast<std::size_t>(item)];
    s.col(1).array() += 2 * item + 2;  // items 0, 2: NME 2, 6
    return std::optional<Eigen::MatrixX2d>(s);
  };
  auto e = evaluate_items(truth, {2, 1, 0}, p);
  ASSERT_TRUE(e) << e.error().message();
  ASSERT_EQ(e->faces.size(), 3u);
  EXPECT_NEAR(e->faces[0]->nme, 6.0, 1e-12);
  EXPECT_FALSE(e->faces[1]);
  EXPECT_NEAR(e->summary.mean_nme, 4.0, 1e-12);
  EXPECT_FALSE(evaluate_items(truth, {3}, p));
}

}  // namespace
}  // namespace avateer::trainer
