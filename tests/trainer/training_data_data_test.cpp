// training_data.h on the shared data: faces68 (68-point and densified through the default
// template's fit) and dlib's example XML.
#include <gtest/gtest.h>

#include <set>

#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/training_data.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

namespace fs = std::filesystem;

TEST(TrainingDataData, Faces68AndDlibExamples) {
  AVATEER_REQUIRE_DATA(faces68, "faces68");
  AVATEER_REQUIRE_DATA(dlib, "faces68-silver/dlib_examples/training_with_face_landmarks.xml");
  auto faces = load_labelled_faces({faces68});
  ASSERT_TRUE(faces) << faces.error().message();
  EXPECT_EQ(faces->size(), 21u);
  std::set<std::string> groups;
  for (const auto& f : *faces) groups.insert(f.group);
  EXPECT_TRUE(groups.count("300vw/001"));
  EXPECT_TRUE(groups.count("lfpw/image"));
  auto xml = load_labelled_faces({dlib});
  ASSERT_TRUE(xml) << xml.error().message();
  EXPECT_GT(xml->size(), 4u);
  for (const auto& f : *xml) EXPECT_EQ(f.shape.rows(), 68);
}

TEST(TrainingDataData, DenseFromThe68PointsThroughTheTemplateFit) {
  AVATEER_REQUIRE_DATA(faces68, "faces68/lfpw");
  const face::FaceTemplate t = face::generate_default_template();
  DataOptions o;
  o.template_ = &t;
  auto faces = load_labelled_faces({faces68}, o);
  ASSERT_TRUE(faces) << faces.error().message();
  ASSERT_EQ(faces->size(), 6u);
  for (const auto& f : *faces) {
    EXPECT_TRUE(f.densified);
    ASSERT_EQ(f.shape.rows(), t.vertex_count());
    for (int k = 0; k < 68; ++k) {
      EXPECT_LT((f.shape.row(t.manifest.ibug68[k]) - f.truth68.row(k)).norm(), 1e-6) << f.image << " point " << k;
    }
  }
}

}  // namespace
}  // namespace avateer::trainer
