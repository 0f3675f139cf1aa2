// auto_fit.h without a detector: the "pts" source (the photo's own 68 points) gives exactly the
// landmarks the trainer's densification gives for the same face (both are face::densify_68), and
// bad .pts files are clear errors naming the file.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/annotator/auto_fit.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/training_data.h"
#include "testing.h"

namespace avateer::annotator {
namespace {

namespace fs = std::filesystem;

// The template's 68 correspondence vertices seen from the front, a face about 150 px wide in a
// 320 x 300 image, slightly off-centre and tilted so that the fit has work to do.
Eigen::MatrixX2d frontal_points68(const face::FaceTemplate& t) {
  Eigen::MatrixX2d p(68, 2);
  const double width = t.neutral.col(0).maxCoeff() - t.neutral.col(0).minCoeff();
  const double s = 150.0 / width, c = std::cos(0.08), si = std::sin(0.08);
  for (int i = 0; i < 68; ++i) {
    const Eigen::Vector3d v = t.neutral.row(t.manifest.ibug68[static_cast<std::size_t>(i)]);
    const double x = s * v.x(), y = -s * v.y();
    p.row(i) << 165 + c * x - si * y + (i % 3) * 0.7, 150 + si * x + c * y - (i % 5) * 0.5;
  }
  return p;
}

void write_face_photo(const fs::path& image, const Eigen::MatrixX2d& pts) {
  cv::Mat m(300, 320, CV_8UC3, cv::Scalar(90, 110, 130));
  for (int i = 0; i < pts.rows(); ++i)
    cv::circle(m, cv::Point(static_cast<int>(pts(i, 0)), static_cast<int>(pts(i, 1))), 2, cv::Scalar(20, 30, 200), -1);
  ASSERT_TRUE(cv::imwrite(image.string(), m));
  ASSERT_TRUE(schema::write_pts(pts_path_for_image(image), pts));
}

TEST(AutoFitPts, SameLandmarksAsTheTrainersDensification) {
  const face::FaceTemplate t = face::generate_default_template();
  testing::ScratchDir dir;
  write_face_photo(dir / "face_1.png", frontal_points68(t));
  auto points = read_pts68(dir / "face_1.pts");
  ASSERT_TRUE(points) << points.error().message();
  auto annotated = auto_fit_image_points(dir / "face_1.png", t, {*points});
  ASSERT_TRUE(annotated) << annotated.error().message();
  ASSERT_EQ(annotated->annotation.faces.size(), 1u);
  EXPECT_EQ(annotated->annotation.image.width, 320);
  EXPECT_EQ(annotated->annotation.template_ref.vertex_count, t.vertex_count());
  EXPECT_TRUE(schema::validate(annotated->annotation));

  auto trained = trainer::load_labelled_data({dir.path()}, {.template_ = &t});
  ASSERT_TRUE(trained) << trained.error().message();
  ASSERT_EQ(trained->faces.size(), 1u);
  const trainer::LabelledFace& f = trained->faces[0];
  ASSERT_TRUE(f.densified);
  const Eigen::MatrixX2d& dense = annotated->annotation.faces[0].landmarks;
  ASSERT_EQ(f.shape.rows(), dense.rows());
  EXPECT_EQ(f.shape, dense) << "one function, the same landmarks: max difference " << (f.shape - dense).cwiseAbs().maxCoeff() << " px";
  EXPECT_EQ(f.densify_rms_px, annotated->faces[0].fit_rms_px);
  EXPECT_EQ(f.truth68, *points);
  // The landing puts the 68 vertices on the points.
  Eigen::MatrixX2d on68(68, 2);
  for (int i = 0; i < 68; ++i) on68.row(i) = dense.row(t.manifest.ibug68[static_cast<std::size_t>(i)]);
  EXPECT_LT((on68 - *points).rowwise().norm().maxCoeff(), 0.05);
}

TEST(AutoFitPts, BadPointsAndImagesNameTheFile) {
  const face::FaceTemplate t = face::generate_default_template();
  testing::ScratchDir dir;
  std::ofstream(dir / "cut.pts") << "version: 1\nn_points: 68\n{\n1 2\n";
  auto cut = read_pts68(dir / "cut.pts");
  ASSERT_FALSE(cut);
  EXPECT_NE(cut.error().message().find("cut.pts"), std::string::npos);
  std::ofstream(dir / "five.pts") << "version: 1\nn_points: 5\n{\n1 2\n3 4\n5 6\n7 8\n9 10\n}\n";
  auto five = read_pts68(dir / "five.pts");
  ASSERT_FALSE(five);
  EXPECT_NE(five.error().message().find("five.pts"), std::string::npos);
  EXPECT_EQ(five.error().field(), "n_points");
  EXPECT_FALSE(read_pts68(dir / "none.pts"));
  std::ofstream(dir / "garbage.jpg") << "\xff\xd8 not a JPEG";
  auto garbage = auto_fit_image_points(dir / "garbage.jpg", t, {frontal_points68(t)});
  ASSERT_FALSE(garbage);
  EXPECT_NE(garbage.error().message().find("garbage.jpg"), std::string::npos);
  write_face_photo(dir / "ok.png", frontal_points68(t));
  auto wrong = auto_fit_image_points(dir / "ok.png", t, {Eigen::MatrixX2d::Zero(5, 2)});
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message().find("ok.png"), std::string::npos);
  EXPECT_NE(wrong.error().field().find("faces[0]"), std::string::npos) << wrong.error().message();
}

}  // namespace
}  // namespace avateer::annotator
