// The trainer's first steps on the real photos of ../shared/data/faces68 (label: data).
#include <gtest/gtest.h>

#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/import_ibug.h"
#include "avateer/trainer/procrustes.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

TEST(TrainerData, ImportsFaces68WithClipsInOneSplit) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  testing::ScratchDir out;
  auto d = import_ibug_folder(root, out.path(), {.name = "faces68", .test_fraction = 0.3, .seed = 3});
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->items.size(), 21u);
  // 21 photos: 17 single photos plus two 300-VW clips of two frames each = 19 groups.
  EXPECT_EQ(d->split.size(), 19u);
  int clip_frames = 0;
  for (const auto& it : d->items) clip_frames += it.group == "300vw/401";
  EXPECT_EQ(clip_frames, 2);
  ASSERT_TRUE(schema::write_dataset(out / "faces68.dataset.json", *d));
  auto back = schema::read_dataset(out / "faces68.dataset.json");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, *d);
  // Every path resolves from the manifest's folder.
  for (const auto& it : back->items) {
    EXPECT_TRUE(std::filesystem::exists(out.path() / it.image)) << it.image;
    EXPECT_TRUE(schema::read_pts(out.path() / it.annotation)) << it.annotation;
  }
}

TEST(TrainerData, ProcrustesOfTheRealShapes) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  auto d = import_ibug_folder(root, root);
  ASSERT_TRUE(d) << d.error().message();
  std::vector<Eigen::MatrixX2d> shapes;
  for (const auto& it : d->items) shapes.push_back(schema::read_pts(root / it.annotation).value());
  auto r = align_shapes(shapes);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_LT(r->iterations, 50);
  // Real faces differ, but after alignment by far less than their size (unit RMS radius).
  EXPECT_GT(r->rms_residual, 0.01);
  EXPECT_LT(r->rms_residual, 0.25) << "RMS residual after GPA, in units of the mean's RMS radius (measured: 0.196)";
  // The mean is an upright face in image axes (y down): eyes (36, 45) level and above the
  // mouth (48, 54); the outer eye corner 36 (subject's right) is on the image's left.
  const Eigen::MatrixX2d& m = r->mean;
  EXPECT_LT(m(36, 0), m(45, 0));
  EXPECT_NEAR(m(36, 1), m(45, 1), 0.05) << "eye corners level in the mean";
  EXPECT_LT(m(36, 1), m(48, 1));
  EXPECT_LT(m(27, 1), m(33, 1));  // nose bridge above nose tip
}

}  // namespace
}  // namespace avateer::trainer
