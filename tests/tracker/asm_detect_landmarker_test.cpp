// Landmarker::create runs the detector its model's BoxPlacement names (asm_core/landmarker.h):
// dlib's HOG detector for "dlib_hog_frontal", the named Haar cascade for older models (and a model
// file written before dlib became the default still loads with its cascade), the default detector
// with a note for "shape_bounds", and an error naming the file for a cascade that is not there.
#include <gtest/gtest.h>

#include "avateer/asm_core/landmarker.h"
#include "avateer/asm_core/model_io.h"
#include "model_io_fixtures.h"
#include "testing.h"

namespace avateer::asm_core {
namespace {

AsmModel model_for(const std::string& detector) {
  // One level: the fixture's odd levels have profiles the searcher does not take (it tests the file
  // format, not the search).
  AsmModel m = fixtures::make_model({.landmarks = 68, .modes = 4, .levels = 1, .patches = false, .seed = 5});
  m.box.detector = detector;
  return m;
}

TEST(AsmDetectLandmarker, RunsTheDetectorTheModelNames) {
  Result<Landmarker> dlib = Landmarker::create(model_for(std::string(kDlibHogName)));
  ASSERT_TRUE(dlib) << dlib.error().message();
  EXPECT_EQ(dlib->detector_name(), kDlibHogName);
  EXPECT_TRUE(dlib->detector_note().empty()) << dlib->detector_note();

  // An old model's Haar cascade, whatever kind the caller's options ask for.
  DetectOptions dlib_options;
  dlib_options.kind = DetectorKind::kDlibHog;
  Result<Landmarker> haar = Landmarker::create(model_for("haarcascade_frontalface_alt2"), dlib_options);
  ASSERT_TRUE(haar) << haar.error().message();
  EXPECT_EQ(haar->detector_name(), "haarcascade_frontalface_alt2");
  EXPECT_TRUE(haar->detector_note().empty()) << haar->detector_note();
  Result<Landmarker> other = Landmarker::create(model_for("haarcascade_frontalface_default"));
  ASSERT_TRUE(other) << other.error().message();
  EXPECT_EQ(other->detector_name(), "haarcascade_frontalface_default") << "another opencv-data cascade, by name";

  // Shape bounds: no detector of its own, the caller's (default: dlib), with a note.
  Result<Landmarker> bounds = Landmarker::create(model_for(std::string(kShapeBoundsName)));
  ASSERT_TRUE(bounds) << bounds.error().message();
  EXPECT_EQ(bounds->detector_name(), kDlibHogName);
  EXPECT_NE(bounds->detector_note().find("shape bounds"), std::string::npos) << bounds->detector_note();
  DetectOptions haar_options;
  haar_options.kind = DetectorKind::kHaarCascade;
  Result<Landmarker> bounds_haar = Landmarker::create(model_for(std::string(kShapeBoundsName)), haar_options);
  ASSERT_TRUE(bounds_haar) << bounds_haar.error().message();
  EXPECT_EQ(bounds_haar->detector_name(), "haarcascade_frontalface_alt2");

  // A cascade the model names but the machine lacks: kIo naming the file looked for.
  Result<Landmarker> missing = Landmarker::create(model_for("my_cascade"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  EXPECT_NE(missing.error().message().find("/usr/share/opencv4/haarcascades/my_cascade.xml"), std::string::npos) << missing.error().message();
  DetectOptions elsewhere;
  elsewhere.cascade = "/opt/cascades/any.xml";
  Result<Landmarker> missing2 = Landmarker::create(model_for("my_cascade"), elsewhere);
  ASSERT_FALSE(missing2);
  EXPECT_NE(missing2.error().message().find("/opt/cascades/my_cascade.xml"), std::string::npos) << "looked for in the options' folder";
}

TEST(AsmDetectLandmarker, AModelWrittenAndReadBackKeepsItsDetector) {
  testing::ScratchDir dir;
  for (const std::string& name : {std::string(kDlibHogName), std::string("haarcascade_frontalface_alt2")}) {
    ASSERT_TRUE(write_model(dir / "m.avtm", model_for(name)));
    Result<AsmModel> back = read_model(dir / "m.avtm");
    ASSERT_TRUE(back) << back.error().message();
    EXPECT_EQ(back->box.detector, name);
    Result<Landmarker> lm = Landmarker::create(std::move(back).value());
    ASSERT_TRUE(lm) << lm.error().message();
    EXPECT_EQ(lm->detector_name(), name);
  }
}

// A model file committed before dlib became the default (the fuzzer's seed, written by the
// encoder of that time): its placement names the Haar cascade, which it still runs. (Its second
// level is the format test's, which the searcher refuses: the Landmarker gets its first level.)
TEST(AsmDetectLandmarker, AnOldHaarModelFileStillLoadsWithItsCascade) {
  const std::filesystem::path old = testing::source_root() / "fuzz/corpus/asm_model/two_levels_1d.avtm";
  ASSERT_TRUE(std::filesystem::is_regular_file(old)) << old;
  Result<AsmModel> m = read_model(old);
  ASSERT_TRUE(m) << m.error().message();
  EXPECT_EQ(m->box.detector, "haarcascade_frontalface_alt2");
  m->levels.resize(1);
  Result<Landmarker> lm = Landmarker::create(std::move(m).value());
  ASSERT_TRUE(lm) << lm.error().message();
  EXPECT_EQ(lm->detector_name(), "haarcascade_frontalface_alt2");
  Result<std::vector<LandmarkedFace>> none = lm->find_faces(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(100)));
  ASSERT_TRUE(none) << none.error().message();
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace avateer::asm_core
