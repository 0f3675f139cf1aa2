// training_data.h: faces from folders of .pts, dlib XML and dataset manifests, 68-point and dense.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/annotation.h"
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

// Real broken files in a folder of good ones: each is reported by name and counted, and the
// others load.
TEST(TrainingData, BadFilesAreCountedByNameAndTheLoadGoesOn) {
  testing::ScratchDir dir;
  const Eigen::MatrixX2d a = ring68(80, 60, 30);
  write_photo(dir / "good_1.png", &a);
  write_photo(dir / "good_2.png", &a);
  write_photo(dir / "cut.png", nullptr);
  std::ofstream(dir / "cut.pts") << "version: 1\nn_points: 68\n{\n1 2\n3 4\n";  // truncated
  write_photo(dir / "five.png", nullptr);
  std::ofstream(dir / "five.pts") << "version: 1\nn_points: 5\n{\n1 2\n3 4\n5 6\n7 8\n9 10\n}\n";  // not 68 points
  std::ofstream(dir / "garbage.jpg") << "\xff\xd8 these are not the bytes of a JPEG";              // undecodable
  ASSERT_TRUE(schema::write_pts(dir / "garbage.pts", a));
  std::ofstream(dir / "broken.avateer.json") << "{\"format\": \"avateer.annotation\", ";  // cut JSON

  auto d = load_labelled_data({dir.path()});
  ASSERT_TRUE(d) << d.error().message();
  ASSERT_EQ(d->faces.size(), 2u);
  EXPECT_EQ(d->faces[0].name, "good_1.png");
  ASSERT_EQ(d->problems.size(), 4u);
  std::string all;
  for (const Error& e : d->problems) all += e.message() + "\n";
  for (const char* name : {"cut.pts", "five.pts", "garbage.jpg", "broken.avateer.json"}) {
    EXPECT_NE(all.find(name), std::string::npos) << name << " in:\n" << all;
  }
  EXPECT_NE(all.find("found 5"), std::string::npos) << all;

  // The strict form fails on the first and counts the rest.
  auto strict = load_labelled_faces({dir.path()});
  ASSERT_FALSE(strict);
  EXPECT_NE(strict.error().message().find("3 more problems"), std::string::npos) << strict.error().message();

  // Dense: the same problems, and the good faces densified.
  const face::FaceTemplate t = face::generate_default_template();
  auto dense = load_labelled_data({dir.path()}, {.template_ = &t});
  ASSERT_TRUE(dense) << dense.error().message();
  EXPECT_EQ(dense->faces.size(), 2u);
  EXPECT_EQ(dense->problems.size(), 4u);
  EXPECT_TRUE(dense->faces[0].densified);
  EXPECT_EQ(dense->faces[0].shape.rows(), t.vertex_count());

  // Nothing usable at all is still an error, and it quotes the problems.
  testing::ScratchDir bad;
  std::ofstream(bad / "cut.pts") << "version: 1\nn_points: 68\n{\n";
  write_photo(bad / "cut.png", nullptr);
  auto none = load_labelled_data({bad.path()});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message().find("1 problem"), std::string::npos) << none.error().message();
  EXPECT_NE(none.error().message().find("cut.pts"), std::string::npos) << none.error().message();
}

// Annotations written apart from their photos (avateer-annotate auto --out): image.path from the
// annotation's folder; a mirror's original is known.
TEST(TrainingData, AnnotationsInAnOutputFolderFindTheirPhotos) {
  testing::ScratchDir dir;
  fs::create_directories(dir / "photos");
  fs::create_directories(dir / "out");
  const Eigen::MatrixX2d a = ring68(80, 60, 30);
  write_photo(dir / "photos/p_1.png", nullptr);
  write_photo(dir / "out/p_1_flip.png", nullptr);
  for (const auto& [json, image] : {std::pair{"p_1", "../photos/p_1.png"}, {"p_1_flip", "p_1_flip.png"}}) {
    schema::Annotation ann;
    ann.image = {image, 160, 120, std::string(64, 'a')};
    ann.template_ref = {"ibug68", 68};
    schema::AnnotatedFace f;
    f.landmarks = a;
    f.visible.assign(68, true);
    ann.faces.push_back(f);
    ASSERT_TRUE(schema::write_annotation(dir / "out" / (std::string(json) + ".avateer.json"), ann));
  }
  auto d = load_labelled_data({dir / "out"});
  ASSERT_TRUE(d) << d.error().message();
  ASSERT_EQ(d->faces.size(), 2u) << (d->problems.empty() ? "" : d->problems[0].message());
  EXPECT_TRUE(d->problems.empty());
  EXPECT_EQ(fs::canonical(d->faces[0].image), fs::canonical(dir / "photos/p_1.png"));
  EXPECT_EQ(d->faces[0].name, "p_1.png");
  EXPECT_EQ(d->faces[0].group, "p");
  EXPECT_EQ(d->faces[1].name, "p_1_flip.png");
  EXPECT_EQ(d->faces[1].group, "p");
  EXPECT_EQ(fs::canonical(d->faces[1].mirror_of), fs::canonical(dir / "photos/p_1.png"));
}

}  // namespace
}  // namespace avateer::trainer
