// training_data.h: faces from folders of .pts, dlib XML and dataset manifests, 68-point and dense.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/training_data.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

namespace fs = std::filesystem;

Eigen::MatrixX2d ring68(double cx, double cy, double r) {
  Eigen::MatrixX2d p(68, 2);
  for (int i = 0; i < 68; ++i) p.row(i) << cx + r * std::cos(i * 0.0924), cy + r * std::sin(i * 0.0924);
  return p;
}

void write_photo(const fs::path& image, const Eigen::MatrixX2d* pts) {
  cv::imwrite(image.string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(40, 80, 120)));
  if (pts) {
    fs::path p = image;
    p.replace_extension(".pts");
    ASSERT_TRUE(schema::write_pts(p, *pts));
  }
}

TEST(TrainingData, FolderOfPtsGivesOneFacePerAnnotatedImageWithGroups) {
  testing::ScratchDir dir;
  fs::create_directories(dir / "clips");
  const Eigen::MatrixX2d a = ring68(80, 60, 30), b = ring68(70, 50, 20);
  write_photo(dir / "clips/007_000001.png", &a);
  write_photo(dir / "clips/007_000002.png", &b);
  write_photo(dir / "clips/unlabelled.png", nullptr);
  auto faces = load_labelled_faces({dir.path()});
  ASSERT_TRUE(faces) << faces.error().message();
  ASSERT_EQ(faces->size(), 2u);
  EXPECT_EQ((*faces)[0].group, "clips/007");
  EXPECT_EQ((*faces)[1].group, "clips/007");
  EXPECT_LT(((*faces)[0].shape - a).cwiseAbs().maxCoeff(), 1e-6) << "0-based in memory, as written";
  EXPECT_FALSE((*faces)[0].densified);
  auto samples = read_samples(*faces);
  ASSERT_TRUE(samples) << samples.error().message();
  EXPECT_EQ((*samples)[1].image.cols, 160);
}

TEST(TrainingData, BadInputsAreClearErrorsNamingTheFile) {
  testing::ScratchDir dir;
  auto missing = load_labelled_faces({dir / "nowhere"});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("nowhere"), std::string::npos) << missing.error().message();

  write_photo(dir / "lonely.png", nullptr);
  auto empty = load_labelled_faces({dir.path()});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message().find("no annotated face"), std::string::npos) << empty.error().message();

  std::ofstream(dir / "lonely.pts") << "version: 1\nn_points: 68\n{\n1 2\n}\n";
  auto bad = load_labelled_faces({dir.path()});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("lonely.pts"), std::string::npos) << bad.error().message();

  auto unreadable = read_samples({LabelledFace{dir / "gone.png", dir / "gone.pts", 0, "g", ring68(0, 0, 1), ring68(0, 0, 1)}});
  ASSERT_FALSE(unreadable);
  EXPECT_NE(unreadable.error().message().find("gone.png"), std::string::npos);
}

}  // namespace
}  // namespace avateer::trainer
