// points68 / largest_face (import_export.h): the 68 correspondence points of 68-point and dense
// annotations, and which face is the largest.
#include <gtest/gtest.h>

#include "avateer/annotator/import_export.h"
#include "avateer/blendshapes/default_template.h"

namespace avateer::annotator {
namespace {

TEST(Export68, DenseAnnotationsGiveTheTemplatesCorrespondenceVertices) {
  const face::FaceTemplate t = face::generate_default_template({.density = 0.5, .blendshapes = false});
  schema::Annotation a;
  a.image = {"p.png", 100, 100, std::string(64, 'a')};
  a.template_ref = {t.manifest.id, t.vertex_count()};
  schema::AnnotatedFace f;
  f.landmarks = Eigen::MatrixX2d::Random(t.vertex_count(), 2);
  a.faces.push_back(f);
  auto p = points68(a, 0, &t);
  ASSERT_TRUE(p) << p.error().message();
  for (int k = 0; k < 68; ++k) EXPECT_EQ(p->row(k), f.landmarks.row(t.manifest.ibug68[k]));
  EXPECT_FALSE(points68(a, 0, nullptr)) << "a dense annotation needs its template";
  EXPECT_FALSE(points68(a, 1, &t)) << "no face 1";
  schema::Annotation b = a;
  b.template_ref = {"ibug68", 68};
  b.faces[0].landmarks = Eigen::MatrixX2d::Random(68, 2);
  EXPECT_EQ(*points68(b, 0, nullptr), b.faces[0].landmarks);
}

TEST(Export68, LargestFaceByBoundingBox) {
  Eigen::MatrixX2d small(2, 2), big(2, 2);
  small << 0, 0, 10, 10;
  big << 5, 5, 40, 30;
  EXPECT_EQ(largest_face({small, big, small}), 1u);
  EXPECT_EQ(largest_face({small}), 0u);
}

}  // namespace
}  // namespace avateer::annotator
