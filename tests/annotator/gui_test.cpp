// The annotator's window (annotator/app.h), driven as a person drives it: avateer-annotate on a
// folder of real faces68 photos, under Xvfb with llvmpipe, with scripts of synthetic input (mouse
// drags, clicks on sliders, keys) that go through the window's own input queue. Every check is on
// the files the window wrote. Skips without a display (exit 3) or without ../shared/data.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "avateer/annotator/import_export.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/dataset.h"
#include "avateer/data_schema/ibug_pts.h"
#include "run_program.h"
#include "testing.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

const face::FaceTemplate& default_tmpl() {
  static const face::FaceTemplate t = face::generate_default_template();
  return t;
}

struct Window {
  avateer::testing::ProgramRun run;
  double zoom = 0;
};

// Runs the window on `photos` with `script`; extra arguments after.
Window run_window(const fs::path& photos, const std::string& script, const fs::path& scratch, const std::vector<std::string>& extra = {}) {
  const fs::path file = scratch / "script.txt";
  std::ofstream(file) << script;
  // 1200 x 800 fits the 1280 x 1024 screen scripts/test gives Xvfb: canvas x 250 .. 860, y 0 .. 774.
  std::vector<std::string> args = {photos.string(), "--script", file.string(), "--width", "1200", "--height", "800"};
  args.insert(args.end(), extra.begin(), extra.end());
  Window w;
  w.run = avateer::testing::run_program(AVATEER_ANNOTATE_BIN, args, scratch);
  std::smatch m;
  static const std::regex zoom_re("zoom ([0-9.eE+-]+)");
  if (std::regex_search(w.run.out, m, zoom_re)) w.zoom = std::stod(m[1]);
  return w;
}

#define REQUIRE_WINDOW(w)                                                                                                          \
  if ((w).run.exited && (w).run.status == 3) GTEST_SKIP() << "no window can be opened here (run under xvfb-run): " << (w).run.err; \
  ASSERT_EQ(avateer::testing::describe((w).run), "exited with 0") << (w).run.out << (w).run.err

schema::AnnotatedFace saved_face(const fs::path& image) {
  auto a = schema::read_annotation(schema::annotation_path_for_image(image));
  EXPECT_TRUE(a) << a.error().message();
  if (!a || a->faces.empty()) return {};
  return a->faces[0];
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b) * 180 / M_PI; }

class AnnotatorWindow : public ::testing::Test {
 protected:
  void copy_photos(const fs::path& from, int n) {
    fs::create_directories(photos);
    for (int i = 1; i <= n; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "image_%04d.png", i);
      fs::copy_file(from / name, photos / name);
      images.push_back(photos / name);
      truths.push_back(from / (std::string(name, 10) + ".pts"));
    }
  }
  avateer::testing::ScratchDir dir;
  fs::path photos = dir / "photos";
  std::vector<fs::path> images, truths;
};

// Open a folder, auto-fit on open, screenshot; PageDown opens (and auto-fits) the next photo.
TEST_F(AnnotatorWindow, OpensAFolderAutoFitsAndTakesAScreenshot) {
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  copy_photos(lfpw, 3);
  const fs::path shot = dir / "autofit.png", shot2 = dir / "next.png";
  const Window w = run_window(photos,
                              "frames 5\nscreenshot " + shot.string() + "\nkey PageDown\nframes 5\nscreenshot " + shot2.string() +
                                  "\nkey F1\nframes 3\nscreenshot " + (dir / "help.png").string() + "\n",
                              dir.path());
  REQUIRE_WINDOW(w);
  EXPECT_NE(w.run.out.find("auto-fitted 1 face(s) with dlib 68-point predictor"), std::string::npos) << w.run.out;
  // The two opened photos are annotated; the third was never opened.
  EXPECT_FALSE(fs::exists(schema::annotation_path_for_image(images[2])));
  for (int i = 0; i < 2; ++i) {
    auto a = schema::read_annotation(schema::annotation_path_for_image(images[i]));
    ASSERT_TRUE(a) << a.error().message();
    ASSERT_EQ(a->faces.size(), 1u);
    EXPECT_EQ(a->template_ref.id, default_tmpl().manifest.id);
    EXPECT_EQ(a->faces[0].landmarks.rows(), default_tmpl().vertex_count());
    EXPECT_EQ(a->faces[0].origin, schema::AnnotationOrigin::kAutoFit);
    // The template landed on the face: its 68 correspondence vertices against the ground truth.
    auto p68 = annotator::points68(*a, 0, &default_tmpl());
    ASSERT_TRUE(p68) << p68.error().message();
    auto truth = schema::read_pts(truths[i]);
    ASSERT_TRUE(truth) << truth.error().message();
    const Eigen::MatrixX2d& gt = *truth;
    const double iod = (gt.row(36) - gt.row(45)).norm();
    const double nme = ((*p68 - gt).rowwise().norm().mean()) / iod;
    std::printf("%s: NME of the 68 correspondence vertices after the auto-fit %.2f%%\n", images[i].filename().c_str(), 100 * nme);
    EXPECT_LT(nme, 0.06);
  }
  for (const fs::path& p : {shot, shot2}) {
    const cv::Mat img = cv::imread(p.string());
    ASSERT_FALSE(img.empty()) << p;
    EXPECT_EQ(img.cols, 1200);
    EXPECT_EQ(img.rows, 800);
    // The wireframe over the face: bright green pixels in the canvas (250 .. 860).
    int green = 0;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 260; x < 850; ++x) {
        const cv::Vec3b c = img.at<cv::Vec3b>(y, x);
        green += c[1] > 150 && c[1] > c[0] + 60 && c[1] > c[2] + 60;
      }
    }
    EXPECT_GT(green, 2000) << p;
  }
}

// A pose drag, sliders (one side, then linked), a vertex drag, undo and redo, a visibility mark, save and flip, each
// checked in the saved annotation.
TEST_F(AnnotatorWindow, ScriptedInputEditsTheSavedAnnotation) {
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  copy_photos(lfpw, 1);
  const fs::path image = images[0];

  Window w = run_window(photos, "frames 3\n", dir.path());
  REQUIRE_WINDOW(w);
  const schema::AnnotatedFace fitted = saved_face(image);
  ASSERT_EQ(fitted.origin, schema::AnnotationOrigin::kAutoFit);

  // Pose: an arcball drag on the photo beside the face turns the template; nothing else changes.
  w = run_window(photos, "frames 3\ndrag 400 700 480 640\nframes 2\nexpect undo 1\nexpect dirty 1\n", dir.path());
  REQUIRE_WINDOW(w);
  const schema::AnnotatedFace posed = saved_face(image);
  EXPECT_GT(angle_between(posed.pose.rotation, fitted.pose.rotation), 2.0);
  EXPECT_EQ(posed.offsets, fitted.offsets);
  EXPECT_EQ(posed.weights, fitted.weights);
  EXPECT_EQ(posed.origin, schema::AnnotationOrigin::kHuman);
  EXPECT_GT(posed.edit_seconds, 0.0);

  // A slider. The auto-fit set AU12's sides apart, so they start unlinked: the slider moves the
  // left side only. Ticking the link box ties them, and the slider then moves both.
  const double fit_l = fitted.weights.contains("AU12_L") ? fitted.weights.at("AU12_L") : 0.0;
  const double fit_r = fitted.weights.contains("AU12_R") ? fitted.weights.at("AU12_R") : 0.0;
  ASSERT_GT(std::abs(fit_l - fit_r), 1e-6) << "this photo's auto-fit was expected to smile unevenly";
  w = run_window(photos, "frames 3\nclick_item AU12_L 0.9\nframes 2\n", dir.path());
  REQUIRE_WINDOW(w);
  const schema::AnnotatedFace one_side = saved_face(image);
  EXPECT_GT(one_side.weights.at("AU12_L"), 0.8);
  EXPECT_EQ(one_side.weights.contains("AU12_R") ? one_side.weights.at("AU12_R") : 0.0, fit_r);
  EXPECT_EQ(one_side.pose, posed.pose);
  EXPECT_GT(one_side.edit_seconds, posed.edit_seconds);
  w = run_window(photos, "frames 3\nclick_item \"link AU12_L\"\nframes 2\nclick_item AU12_L 0.75\nframes 2\n", dir.path());
  REQUIRE_WINDOW(w);
  const schema::AnnotatedFace smiled = saved_face(image);
  ASSERT_TRUE(smiled.weights.contains("AU12_L") && smiled.weights.contains("AU12_R"));
  EXPECT_NEAR(smiled.weights.at("AU12_L"), 0.75, 0.05);
  EXPECT_EQ(smiled.weights.at("AU12_L"), smiled.weights.at("AU12_R"));
  EXPECT_EQ(smiled.pose, posed.pose);

  // A vertex drag: the vertex follows the mouse, its neighbours less, far vertices not at all.
  const int v = default_tmpl().manifest.ibug68[48];  // the left mouth corner
  w = run_window(photos, "frames 3\ndrag_vertex " + std::to_string(v) + " 24 -16\nframes 2\n", dir.path());
  REQUIRE_WINDOW(w);
  ASSERT_GT(w.zoom, 0);
  const schema::AnnotatedFace dragged = saved_face(image);
  const Eigen::Vector2d moved = dragged.landmarks.row(v) - smiled.landmarks.row(v);
  EXPECT_NEAR(moved.x(), 24 / w.zoom, 0.05 + 1 / w.zoom) << "zoom " << w.zoom;
  EXPECT_NEAR(moved.y(), -16 / w.zoom, 0.05 + 1 / w.zoom);
  int partly = 0, still = 0;
  for (int i = 0; i < default_tmpl().vertex_count(); ++i) {
    const double d = (dragged.landmarks.row(i) - smiled.landmarks.row(i)).norm();
    partly += d > 0.05 * moved.norm() && d < 0.95 * moved.norm();
    still += d < 1e-9;
  }
  EXPECT_GT(partly, 3) << "the falloff moves the neighbourhood";
  EXPECT_GT(still, default_tmpl().vertex_count() / 2) << "far vertices stay";

  // Undo a second drag (Ctrl+Z), then redo and undo again, save with Ctrl+S: as before it.
  const int v2 = default_tmpl().manifest.ibug68[30];  // the nose tip
  w = run_window(photos,
                 "frames 3\ndrag_vertex " + std::to_string(v2) +
                     " 0 30\nframes 2\nkey Z ctrl\nframes 2\nkey Y ctrl\nframes 2\nkey Z ctrl\nframes 2\nkey S ctrl\nframes 2\nexpect dirty 0\n",
                 dir.path());
  REQUIRE_WINDOW(w);
  const schema::AnnotatedFace undone = saved_face(image);
  EXPECT_LT((undone.landmarks - dragged.landmarks).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(undone.offsets, dragged.offsets);

  // Mark a vertex occluded: shift-click selects it, O marks it.
  const int v3 = default_tmpl().manifest.ibug68[8];  // the chin
  ASSERT_TRUE(undone.visible[static_cast<std::size_t>(v3)]);
  w = run_window(photos, "frames 3\nclick_vertex " + std::to_string(v3) + " shift\nframes 2\nkey O\nframes 2\nexpect marks 1\n", dir.path());
  REQUIRE_WINDOW(w);
  const schema::AnnotatedFace marked = saved_face(image);
  EXPECT_FALSE(marked.visible[static_cast<std::size_t>(v3)]);
  EXPECT_LT((marked.landmarks - undone.landmarks).cwiseAbs().maxCoeff(), 1e-9);

  // Flip (F): the mirrored photo and its index-invariant annotation.
  w = run_window(photos, "frames 3\nkey F\nframes 3\n", dir.path());
  REQUIRE_WINDOW(w);
  const fs::path mirrored = schema::flipped_image_path(image);
  const cv::Mat original = cv::imread(image.string()), flipped = cv::imread(mirrored.string());
  ASSERT_FALSE(flipped.empty()) << mirrored;
  cv::Mat expected;
  cv::flip(original, expected, 1);
  EXPECT_EQ(cv::norm(expected, flipped, cv::NORM_INF), 0.0);
  auto m = schema::read_annotation(schema::annotation_path_for_image(mirrored));
  ASSERT_TRUE(m) << m.error().message();
  const schema::AnnotatedFace& mf = m->faces.at(0);
  ASSERT_TRUE(mf.flipped_from);
  const auto& sym = default_tmpl().manifest.symmetry;
  double worst = 0;
  for (int i = 0; i < default_tmpl().vertex_count(); ++i) {
    const int s = *sym[static_cast<std::size_t>(i)];
    worst = std::max(worst, std::abs(mf.landmarks(i, 0) - (original.cols - 1 - marked.landmarks(s, 0))));
    worst = std::max(worst, std::abs(mf.landmarks(i, 1) - marked.landmarks(s, 1)));
    EXPECT_EQ(mf.visible[static_cast<std::size_t>(i)], marked.visible[static_cast<std::size_t>(s)]);
  }
  EXPECT_LT(worst, 1e-6);
}

// A dataset manifest opens the same way: its photos, in its order, each auto-fitted when opened.
TEST_F(AnnotatorWindow, OpensADatasetManifest) {
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  copy_photos(lfpw, 2);
  schema::DatasetManifest d;
  d.name = "two";
  d.landmark_scheme = "ibug68";
  for (int i = 1; i >= 0; --i) {  // the manifest's order, not the folder's
    const std::string stem = images[static_cast<std::size_t>(i)].stem().string();
    d.items.push_back({"photos/" + stem + ".png", "photos/" + stem + ".pts", 0, stem});
    d.split[stem] = schema::Split::kTrain;
  }
  const fs::path manifest = dir / "two.dataset.json";
  ASSERT_TRUE(schema::write_dataset(manifest, d));
  const Window w = run_window(manifest, "frames 3\nexpect image 0\nexpect faces 1\nkey PageDown\nframes 3\nexpect image 1\n", dir.path());
  REQUIRE_WINDOW(w);
  EXPECT_NE(w.run.out.find("opened image_0002.png"), std::string::npos) << w.run.out;
  EXPECT_LT(w.run.out.find("opened image_0002.png"), w.run.out.find("opened image_0001.png")) << w.run.out;
  for (const fs::path& image : images) EXPECT_TRUE(schema::read_annotation(schema::annotation_path_for_image(image))) << image;
}

// A bad script is refused before any window opens, naming the file and the line.
TEST_F(AnnotatorWindow, ABadScriptNamesItsLine) {
  fs::create_directories(photos);
  const Window w = run_window(photos, "frames 2\ndrag 1 2 3\n", dir.path());
  EXPECT_EQ(avateer::testing::describe(w.run), "exited with 1");
  EXPECT_NE(w.run.err.find("script.txt:2"), std::string::npos) << w.run.err;
}

}  // namespace
