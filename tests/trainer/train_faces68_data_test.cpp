// The ASM on the real photos of ../shared/data/faces68 (label: data): overfitting three photos.
// The 7-fold cross-validation is in train_faces68_cv_data_test.cpp.
#include <gtest/gtest.h>

#include <iostream>

#include "avateer/asm_core/search.h"
#include "faces68_photos.h"
#include "testing.h"

namespace avateer::trainer {
namespace {

using namespace faces68;

TEST(TrainFaces68Data, OverfitsThreePhotos) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  std::vector<Face> faces = load_faces68(root);
  ASSERT_EQ(faces.size(), 21u);
  std::vector<TrainingSample> train_set;
  for (int k : {0, 5, 12}) train_set.push_back(faces[static_cast<std::size_t>(k)].sample);
  TrainOptions o = faces68_options();
  o.detector_cascade.clear();  // GT boxes: shape bounds
  o.variance_share = 1.0;      // every mode: the training shapes are then exactly representable
  o.clamp_sigmas = 3.0;
  o.flip = false;  // the three faces themselves (mirrors would add three others)
  Result<asm_core::AsmModel> model = train(train_set, o);
  ASSERT_TRUE(model) << model.error().message();
  for (const TrainingSample& s : train_set) {
    const asm_core::FaceBox box = asm_core::box_for_shape(model->box, s.shape);
    Result<asm_core::FitResult> r = asm_core::fit(*model, s.image, box);
    ASSERT_TRUE(r) << r.error().message();
    const double e = nme(r->shape, s.shape);
    // Tracking from the truth stays on it.
    Result<asm_core::FitResult> tracked = asm_core::fit_from(*model, s.image, s.shape);
    ASSERT_TRUE(tracked);
    EXPECT_LT(nme(tracked->shape, s.shape), 0.005);
    std::cout << "overfit NME " << 100 * e << "%  quality " << r->quality << "\n";
    EXPECT_LT(e, 0.02);
  }
}

}  // namespace
}  // namespace avateer::trainer
