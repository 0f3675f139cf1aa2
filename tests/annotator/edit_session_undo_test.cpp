// The session's undo, recovery and edit-time rules that the window relies on (edit_session.h):
// no-op edits leave no trace, a step is taken only when something changes, a recovery file goes
// once the session is clean again, and edit time survives re-fits and is saved on its own.
#include <gtest/gtest.h>

#include "avateer/annotator/edit_session.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/files.h"
#include "testing.h"

namespace avateer::annotator {
namespace {
namespace fs = std::filesystem;

const face::FaceTemplate& tmpl() {
  static const face::FaceTemplate t = face::generate_default_template();
  return t;
}

FaceEdit frontal() {
  FaceEdit e;
  e.state.camera.model = schema::CameraModel::kWeakPerspective;
  e.state.camera.focal_px = 1500;
  e.state.camera.principal_px = {320, 240};
  e.origin = schema::AnnotationOrigin::kAutoFit;
  return e;
}

schema::Annotation annotation_of(const FaceEdit& e) {
  schema::Annotation a;
  a.image = {"photo.jpg", 640, 480, schema::sha256_hex(std::string_view("photo bytes"))};
  a.template_ref = {tmpl().manifest.id, tmpl().vertex_count()};
  a.faces.push_back(to_annotated_face(tmpl(), e).value());
  return a;
}

class SessionRules : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(schema::write_annotation(schema::annotation_path_for_image(image), annotation_of(frontal()))); }
  EditSession open() { return EditSession::open(tmpl(), image, {}).value(); }
  avateer::testing::ScratchDir dir;
  fs::path image = dir / "photo.jpg";
};

TEST_F(SessionRules, AnUnchangedFaceIsNoEditAtAll) {
  EditSession s = open();
  s.begin_edit();
  ASSERT_TRUE(s.set_face(0, s.face(0)));  // e.g. "Occluded" on vertices already marked
  EXPECT_FALSE(s.dirty());
  EXPECT_FALSE(s.can_undo());
  EXPECT_EQ(s.face(0).origin, schema::AnnotationOrigin::kAutoFit) << "still the auto-fit, not a human edit";
}

TEST_F(SessionRules, BeginEditWithoutAChangeKeepsRedo) {
  EditSession s = open();
  s.begin_edit();
  ASSERT_TRUE(s.set_face(0, set_weight(tmpl(), s.face(0), "AU26", 0.5, false)));
  ASSERT_TRUE(s.undo());
  ASSERT_TRUE(s.can_redo());
  s.begin_edit();  // a click on a slider that does not move it
  EXPECT_TRUE(s.can_redo());
  ASSERT_TRUE(s.redo());
  EXPECT_DOUBLE_EQ(s.face(0).state.weights.at("AU26"), 0.5);
}

TEST_F(SessionRules, UndoneToTheSavedStateTheRecoveryFileGoes) {
  EditSession s = open();
  ASSERT_TRUE(s.tick(0, true));
  s.begin_edit();
  ASSERT_TRUE(s.set_face(0, set_weight(tmpl(), s.face(0), "AU26", 0.5, false)));
  ASSERT_TRUE(s.tick(3, true));  // past recovery_seconds: written
  ASSERT_TRUE(fs::exists(s.recovery_path()));
  ASSERT_TRUE(s.undo());
  EXPECT_FALSE(s.dirty());
  ASSERT_TRUE(s.tick(3.1, true));
  EXPECT_FALSE(fs::exists(s.recovery_path())) << "it would bring the undone edit back after a crash";
  EditSession again = open();
  EXPECT_FALSE(again.recovered());
}

TEST_F(SessionRules, EditTimeSurvivesARefitAndIsSavedOnItsOwn) {
  EditSession s = open();
  ASSERT_TRUE(s.tick(0, true));
  ASSERT_TRUE(s.tick(4, true));  // four seconds of looking and thinking, no edit
  EXPECT_NEAR(s.face(0).edit_seconds, 4, 1e-9);
  EXPECT_FALSE(s.dirty());
  EXPECT_TRUE(s.edit_time_unsaved());
  ASSERT_TRUE(s.tick(31, false));  // autosave time: the edit time alone is worth a save
  EXPECT_FALSE(s.edit_time_unsaved());
  auto saved = schema::read_annotation(s.annotation_path());
  ASSERT_TRUE(saved) << saved.error().message();
  EXPECT_GT(saved->faces.at(0).edit_seconds, 3.9);
  const double spent = s.face(0).edit_seconds;  // 4 s, and the idle allowance after them
  FaceEdit refit = frontal();
  refit.state.weights["AU26"] = 0.3;
  ASSERT_TRUE(s.set_annotation(annotation_of(refit)));  // a re-fit ("A") keeps the time spent
  EXPECT_EQ(s.face(0).edit_seconds, spent);
  EXPECT_TRUE(s.dirty());
}

}  // namespace
}  // namespace avateer::annotator
