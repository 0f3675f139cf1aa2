// Tests of the annotator window's private pieces, without a window: the pose edits (gui_pose.h),
// the canvas view (gui_overlay.h, View only), the script parser and key names (gui_input.h), and
// InputQueue::feed() against a bare Dear ImGui context (no rendering, no GLFW calls).
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>
#include <imgui.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "avateer/blendshapes/projection.h"
#include "gui_input.h"
#include "gui_overlay.h"
#include "gui_pose.h"

namespace avateer::annotator::gui {
namespace {

using schema::Camera;
using schema::CameraModel;
using schema::Pose;
constexpr double kDeg = std::numbers::pi / 180.0;

// --- gui_pose.h ---------------------------------------------------------------------------------

Eigen::Vector3d camera_of(const Pose& p, const Eigen::Vector3d& x) { return p.scale * (p.rotation * x) + p.translation; }

Pose some_pose() {
  Pose p;
  p.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()) *
               Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ());
  p.translation = {0.02, -0.01, -0.7};
  p.scale = 1.2;
  return p;
}

Eigen::Vector2d pixel_of(const Pose& pose, const Camera& camera, const Eigen::Vector3d& x) {
  Eigen::MatrixX3d pts(1, 3);
  pts.row(0) = x.transpose();
  return face::project(pts, pose, camera).pixels.row(0).transpose();
}

TEST(Arcball, IdentityWhenFromEqualsTo) {
  const Eigen::Vector2d c(400, 300);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(400, 300), Eigen::Vector2d(450, 260), Eigen::Vector2d(900, 50)}) {
    EXPECT_NEAR(arcball(c, 200, p, p).angularDistance(Eigen::Quaterniond::Identity()), 0, 1e-12);
  }
  // A ball without size does nothing.
  EXPECT_NEAR(arcball(c, 0, {400, 300}, {500, 300}).angularDistance(Eigen::Quaterniond::Identity()), 0, 1e-12);
}

// From the centre, the sphere point is +Z. Dragging right by a = dx / radius reaches
// (a, 0, sqrt(1 - a^2)): the rotation taking +Z toward +X is about +Z x +X = +Y, positive angle asin(a).
TEST(Arcball, DragRightThroughCentreRotatesAboutPlusY) {
  const Eigen::AngleAxisd aa(arcball({400, 300}, 200, {400, 300}, {500, 300}));
  EXPECT_NEAR(aa.angle(), std::asin(0.5), 1e-12);
  EXPECT_TRUE(aa.axis().isApprox(Eigen::Vector3d::UnitY(), 1e-12)) << aa.axis().transpose();
}

// Window y is down, so dragging down reaches (0, -b, sqrt(1 - b^2)): the axis is +Z x -Y = +X,
// positive angle (the top of the face comes toward the viewer, the front goes down).
TEST(Arcball, DragDownThroughCentreRotatesAboutPlusX) {
  const Eigen::AngleAxisd aa(arcball({400, 300}, 200, {400, 300}, {400, 400}));
  EXPECT_NEAR(aa.angle(), std::asin(0.5), 1e-12);
  EXPECT_TRUE(aa.axis().isApprox(Eigen::Vector3d::UnitX(), 1e-12)) << aa.axis().transpose();
  // Dragging up: about -X, the front (+Z) goes up.
  const Eigen::AngleAxisd up(arcball({400, 300}, 200, {400, 300}, {400, 200}));
  EXPECT_TRUE(up.axis().isApprox(-Eigen::Vector3d::UnitX(), 1e-12)) << up.axis().transpose();
}

// Outside the ball the points lie on the rim: from the right (+X) to above (+Y, window up) is a
// counter-clockwise turn on screen, +90 degrees about +Z (toward the viewer).
TEST(Arcball, OutsideTheBallRotatesAboutTheViewAxis) {
  const Eigen::AngleAxisd aa(arcball({0, 0}, 10, {50, 0}, {0, -50}));
  EXPECT_NEAR(aa.angle(), std::numbers::pi / 2, 1e-12);
  EXPECT_TRUE(aa.axis().isApprox(Eigen::Vector3d::UnitZ(), 1e-12)) << aa.axis().transpose();
}

TEST(RotateAbout, KeepsThePivotFixedAndComposesInCameraSpace) {
  const Pose p = some_pose();
  const Eigen::Vector3d pivot(0.01, 0.03, 0.05);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, -0.5).normalized()));
  const Pose r = rotate_about(p, q, pivot);
  EXPECT_TRUE(camera_of(r, pivot).isApprox(camera_of(p, pivot), 1e-12));
  EXPECT_NEAR(r.rotation.angularDistance(q * p.rotation), 0, 1e-12);
  EXPECT_EQ(r.scale, p.scale);
  // Another point turns by q about the pivot's camera position.
  const Eigen::Vector3d x(-0.04, 0.02, 0.01), c = camera_of(p, pivot);
  EXPECT_TRUE(camera_of(r, x).isApprox(c + q * (camera_of(p, x) - c), 1e-12));
}

TEST(TranslateInImage, MovesTheProjectedPivotByDelta) {
  const Eigen::Vector3d pivot(0.01, 0.03, 0.05);
  for (const CameraModel model : {CameraModel::kPinhole, CameraModel::kWeakPerspective}) {
    SCOPED_TRACE(model == CameraModel::kPinhole ? "pinhole" : "weak perspective");
    const Camera cam{.model = model, .focal_px = 900, .principal_px = {320, 240}};
    const Pose p = some_pose();
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(25, 0), Eigen::Vector2d(0, -13), Eigen::Vector2d(-7.5, 40)}) {
      const Pose t = translate_in_image(p, cam, pivot, d);
      const Eigen::Vector2d moved = pixel_of(t, cam, pivot) - pixel_of(p, cam, pivot);
      EXPECT_NEAR(moved.x(), d.x(), 1e-9);
      EXPECT_NEAR(moved.y(), d.y(), 1e-9);
      EXPECT_EQ(t.translation.z(), p.translation.z());  // at its depth
      EXPECT_EQ(t.rotation.coeffs(), p.rotation.coeffs());
      EXPECT_EQ(t.scale, p.scale);
    }
  }
}

TEST(ScaleAbout, KeepsThePivotFixedAndMultipliesTheScale) {
  const Pose p = some_pose();
  const Eigen::Vector3d pivot(0.01, 0.03, 0.05);
  const Pose s = scale_about(p, 1.25, pivot);
  EXPECT_DOUBLE_EQ(s.scale, p.scale * 1.25);
  EXPECT_TRUE(camera_of(s, pivot).isApprox(camera_of(p, pivot), 1e-12));
  EXPECT_EQ(s.rotation.coeffs(), p.rotation.coeffs());
  // A factor that is not positive and finite changes nothing.
  for (const double bad : {0.0, -2.0, std::nan(""), std::numeric_limits<double>::infinity()}) EXPECT_EQ(scale_about(p, bad, pivot), p) << bad;
}

Eigen::Matrix3d rx(double a) {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return m;
}
Eigen::Matrix3d ry(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Eigen::Matrix3d rz(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}

TEST(Euler, RoundTripsAndMatchesRyRxRz) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> any(-179, 179), pitch(-88.9, 88.9);
  for (int i = 0; i < 500; ++i) {
    const Euler e{.yaw = any(rng), .pitch = pitch(rng), .roll = any(rng)};
    const Eigen::Quaterniond q = rotation_of(e);
    const Eigen::Matrix3d expected = ry(e.yaw * kDeg) * rx(e.pitch * kDeg) * rz(e.roll * kDeg);
    ASSERT_TRUE(q.toRotationMatrix().isApprox(expected, 1e-12)) << e.yaw << " " << e.pitch << " " << e.roll;
    const Euler back = euler_of(q);
    ASSERT_NEAR(back.yaw, e.yaw, 1e-7);
    ASSERT_NEAR(back.pitch, e.pitch, 1e-7);
    ASSERT_NEAR(back.roll, e.roll, 1e-7);
    // euler_of of any quaternion (also not normalised) rebuilds the same rotation.
    const Eigen::Quaterniond r = Eigen::Quaterniond(Eigen::Vector4d::Random()).normalized();
    const Eigen::Quaterniond unnormalised(r.coeffs() * 3.0);
    ASSERT_NEAR(rotation_of(euler_of(unnormalised)).angularDistance(r), 0, 1e-9);
  }
  // Signs: yaw +90 takes +Z (toward the viewer) to +X; pitch +90 takes +Y to +Z; roll +90 takes +X to +Y.
  EXPECT_TRUE((rotation_of({.yaw = 90}) * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE((rotation_of({.pitch = 90}) * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE((rotation_of({.roll = 90}) * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

// --- gui_overlay.h: View ------------------------------------------------------------------------

View some_view() {
  View v;
  v.origin = {12, 34};
  v.size = {800, 600};
  v.zoom = 0.37;
  v.pan = {-15.5, 22};
  return v;
}

TEST(View, ToWindowAndToImageAreInverse) {
  const View v = some_view();
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(1919.5, 1079.5), Eigen::Vector2d(123.25, -40)}) {
    EXPECT_LT((v.to_image(v.to_window(p)) - p).norm(), 1e-9) << p.transpose();
    EXPECT_LT((v.to_window(v.to_image(p)) - p).norm(), 1e-9) << p.transpose();
  }
  // The photo's top-left corner is at origin + pan.
  EXPECT_TRUE(v.to_window({-0.5, -0.5}).isApprox(v.origin + v.pan));
}

void expect_fits_centred(View v, int w, int h, bool width_limits) {
  v.fit(w, h);
  const Eigen::Vector2d tl = v.to_window({-0.5, -0.5}), br = v.to_window({w - 0.5, h - 0.5});
  EXPECT_TRUE((0.5 * (tl + br)).isApprox(v.origin + 0.5 * v.size, 1e-12)) << tl.transpose() << " / " << br.transpose();
  EXPECT_GE(tl.x(), v.origin.x() - 1e-9);
  EXPECT_GE(tl.y(), v.origin.y() - 1e-9);
  EXPECT_LE(br.x(), v.origin.x() + v.size.x() + 1e-9);
  EXPECT_LE(br.y(), v.origin.y() + v.size.y() + 1e-9);
  // The limiting side fills the canvas.
  if (width_limits) {
    EXPECT_NEAR(br.x() - tl.x(), v.size.x(), 1e-9);
  } else {
    EXPECT_NEAR(br.y() - tl.y(), v.size.y(), 1e-9);
  }
}

TEST(View, FitCentresAndFitsBothAspects) {
  {
    SCOPED_TRACE("wide image in a 4:3 canvas");
    expect_fits_centred(some_view(), 1920, 1080, true);
  }
  {
    SCOPED_TRACE("tall image in a 4:3 canvas");
    expect_fits_centred(some_view(), 480, 640, false);
  }
  {
    SCOPED_TRACE("small image is enlarged");
    expect_fits_centred(some_view(), 40, 20, true);
  }
}

TEST(View, ZoomAtKeepsThePointUnderTheCursor) {
  for (const double factor : {1.1, 0.5, 3.0}) {
    View v = some_view();
    const Eigen::Vector2d cursor(301, 255), under = v.to_image(cursor);
    v.zoom_at(cursor, factor);
    EXPECT_NEAR(v.zoom, some_view().zoom * factor, 1e-12);
    EXPECT_TRUE(v.to_window(under).isApprox(cursor, 1e-12)) << factor;
  }
  // Clamped zoom still keeps the point.
  View v = some_view();
  const Eigen::Vector2d cursor(100, 100), under = v.to_image(cursor);
  v.zoom_at(cursor, 1e9);
  EXPECT_EQ(v.zoom, 1e3);
  EXPECT_TRUE(v.to_window(under).isApprox(cursor, 1e-9));
}

// --- gui_input.h: scripts -----------------------------------------------------------------------

using K = ScriptCommand::Kind;

ScriptCommand one(const std::string& line) {
  auto r = parse_script(line, "t.txt");
  EXPECT_TRUE(r.ok()) << line << ": " << (r ? "" : r.error().message());
  if (!r || r->size() != 1) {
    ADD_FAILURE() << line << " did not give one command";
    return {};
  }
  return r->front();
}

std::vector<double> nums(std::initializer_list<double> v) { return v; }

TEST(ParseScript, EveryCommand) {
  ScriptCommand c = one("frames 3");
  EXPECT_EQ(c.kind, K::kFrames);
  EXPECT_EQ(c.numbers, nums({3}));
  c = one("sleep 0.25");
  EXPECT_EQ(c.kind, K::kSleep);
  EXPECT_EQ(c.numbers, nums({0.25}));
  c = one("move 10 -20.5");
  EXPECT_EQ(c.kind, K::kMove);
  EXPECT_EQ(c.numbers, nums({10, -20.5}));
  c = one("press right");
  EXPECT_EQ(c.kind, K::kPress);
  EXPECT_EQ(c.button, 1);
  EXPECT_TRUE(c.numbers.empty());
  c = one("release middle");
  EXPECT_EQ(c.kind, K::kRelease);
  EXPECT_EQ(c.button, 2);
  c = one("press");
  EXPECT_EQ(c.button, 0);
  c = one("scroll -2");
  EXPECT_EQ(c.kind, K::kScroll);
  EXPECT_EQ(c.numbers, nums({-2}));
  c = one("key Z ctrl shift");
  EXPECT_EQ(c.kind, K::kKey);
  EXPECT_EQ(c.text, "Z");
  EXPECT_EQ(c.key, GLFW_KEY_Z);
  EXPECT_EQ(c.mods, GLFW_MOD_CONTROL | GLFW_MOD_SHIFT);
  c = one("key F5 alt");
  EXPECT_EQ(c.key, GLFW_KEY_F5);
  EXPECT_EQ(c.mods, GLFW_MOD_ALT);
  c = one("key PageDown");
  EXPECT_EQ(c.key, GLFW_KEY_PAGE_DOWN);
  EXPECT_EQ(c.mods, 0);
  c = one("type hello world");
  EXPECT_EQ(c.kind, K::kType);
  EXPECT_EQ(c.text, "hello world");
  c = one("drag 1 2 3 4");
  EXPECT_EQ(c.kind, K::kDrag);
  EXPECT_EQ(c.numbers, nums({1, 2, 3, 4}));
  EXPECT_EQ(c.button, 0);
  c = one("drag 1 2 3 4 right");
  EXPECT_EQ(c.button, 1);
  c = one("click_item Save");
  EXPECT_EQ(c.kind, K::kClickItem);
  EXPECT_EQ(c.text, "Save");
  EXPECT_TRUE(c.numbers.empty());
  c = one("click_item yaw 0.25");
  EXPECT_EQ(c.numbers, nums({0.25}));
  c = one("click_item \"Open folder\" 0.25 0.75");
  EXPECT_EQ(c.text, "Open folder");
  EXPECT_EQ(c.numbers, nums({0.25, 0.75}));
  c = one("drag_vertex 12 5 -3 middle");
  EXPECT_EQ(c.kind, K::kDragVertex);
  EXPECT_EQ(c.numbers, nums({12, 5, -3}));
  EXPECT_EQ(c.button, 2);
  c = one("click_vertex 7 shift");
  EXPECT_EQ(c.kind, K::kClickVertex);
  EXPECT_EQ(c.numbers, nums({7}));
  EXPECT_EQ(c.mods, GLFW_MOD_SHIFT);
  c = one("screenshot \"out dir/a b.png\"");
  EXPECT_EQ(c.kind, K::kScreenshot);
  EXPECT_EQ(c.text, "out dir/a b.png");
  c = one("expect faces 2");
  EXPECT_EQ(c.kind, K::kExpect);
  EXPECT_EQ(c.text, "faces");
  EXPECT_EQ(c.numbers, nums({2}));
  c = one("quit");
  EXPECT_EQ(c.kind, K::kQuit);
}

TEST(ParseScript, SkipsCommentsAndBlankLinesAndCountsThem) {
  auto r = parse_script("# a script\n\n   \t\nframes 2  # wait\r\n  # indented comment\nmove 1 2\nquit", "s.txt");
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[0].kind, K::kFrames);
  EXPECT_EQ((*r)[0].line, 4);
  EXPECT_EQ((*r)[1].line, 6);
  EXPECT_EQ((*r)[2].kind, K::kQuit);
  EXPECT_EQ((*r)[2].line, 7);
  auto empty = parse_script("", "e.txt");
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

// The quoted text keeps its spaces, and a '#' inside quotes is not a comment.
TEST(ParseScript, QuotedLabels) {
  EXPECT_EQ(one("click_item \"Auto fit  #2\"").text, "Auto fit  #2");
  EXPECT_EQ(one("type \"a  b\"").text, "a  b");
}

// Every bad line fails the script with the source and its 1-based line ("file.txt:3").
TEST(ParseScript, ErrorsNameTheSourceAndLine) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"jump 1", "unknown command"},
      {"move 1", "move"},      // too few numbers
      {"move 1 2 3", "move"},  // too many
      {"click_item a 1 2 3", "click_item"},
      {"quit 1", "quit"},
      {"move 1 x", "'x'"},  // not a number
      {"move 1 2px", "'2px'"},
      {"move nan 1", "'nan'"},
      {"move 1 inf", "'inf'"},
      {"scroll -infinity", "'-infinity'"},
      {"move 1e6 0", "'1e6'"},  // out of range
      {"click_item \"Open folder", "unterminated"},
      {"key Foo", "unknown key 'Foo'"},
      {"key", "needs an argument"},
      {"frames -1", "negative"},
      {"sleep -0.5", "negative"},
      {"click_vertex 1.5", "whole number"},
      {"drag_vertex 2.5 1 1", "whole number"},
      {"click_vertex -1", "whole number"},
  };
  for (const auto& [line, what] : bad) {
    auto r = parse_script("frames 1\n# fine\n" + line + "\nquit\n", "file.txt");
    ASSERT_FALSE(r.ok()) << line;
    const std::string m = r.error().message();
    EXPECT_EQ(r.error().source(), "file.txt:3") << line << " -> " << m;
    EXPECT_EQ(m.rfind("file.txt:3: ", 0), 0u) << line << " -> " << m;
    EXPECT_NE(m.find(what), std::string::npos) << line << " -> " << m << " (expected '" << what << "')";
  }
}

// `type TEXT` types its text: words that are buttons or modifiers elsewhere are text here.
TEST(ParseScript, TypeKeepsButtonAndModifierWords) {
  const ScriptCommand c = one("type turn left then shift 2");
  EXPECT_EQ(c.text, "turn left then shift 2");
  EXPECT_EQ(c.mods, 0);
  EXPECT_EQ(c.button, 0);
}

TEST(KeyCode, NamesAndUnknowns) {
  for (char c = 'A'; c <= 'Z'; ++c) {
    EXPECT_EQ(key_code(std::string(1, c)), GLFW_KEY_A + (c - 'A'));
    EXPECT_EQ(key_code(std::string(1, static_cast<char>(c - 'A' + 'a'))), GLFW_KEY_A + (c - 'A'));
  }
  for (char c = '0'; c <= '9'; ++c) EXPECT_EQ(key_code(std::string(1, c)), GLFW_KEY_0 + (c - '0'));
  for (int n = 1; n <= 12; ++n) EXPECT_EQ(key_code("F" + std::to_string(n)), GLFW_KEY_F1 + n - 1) << n;
  const std::vector<std::pair<std::string, int>> named = {
      {"Left", GLFW_KEY_LEFT},      {"Right", GLFW_KEY_RIGHT},        {"Up", GLFW_KEY_UP},         {"Down", GLFW_KEY_DOWN},
      {"PageUp", GLFW_KEY_PAGE_UP}, {"PageDown", GLFW_KEY_PAGE_DOWN}, {"Tab", GLFW_KEY_TAB},       {"Escape", GLFW_KEY_ESCAPE},
      {"Enter", GLFW_KEY_ENTER},    {"Space", GLFW_KEY_SPACE},        {"Delete", GLFW_KEY_DELETE}, {"Plus", GLFW_KEY_EQUAL},
      {"Minus", GLFW_KEY_MINUS},
  };
  for (const auto& [name, code] : named) EXPECT_EQ(key_code(name), code) << name;
  for (const char* unknown : {"", "Foo", "F0", "F13", "F1x", "AB", "left", "!", "Ctrl"}) {
    EXPECT_EQ(key_code(unknown), -1) << "'" << unknown << "'";
  }
}

// --- gui_input.h: InputQueue::feed --------------------------------------------------------------

class Feed : public ::testing::Test {
 protected:
  void SetUp() override {
    ImGui::CreateContext();
    ImGui::GetIO().DisplaySize = ImVec2(800, 600);
    InputQueue::map_keys();
  }
  void TearDown() override { ImGui::DestroyContext(); }
  static InputEvent button(int b, bool down) { return {.kind = InputEvent::Kind::kMouseButton, .code = b, .down = down}; }
  static InputEvent key(int k, bool down, int mods = 0) { return {.kind = InputEvent::Kind::kKey, .code = k, .down = down, .mods = mods}; }
  static InputEvent move(double x, double y) { return {.kind = InputEvent::Kind::kMouseMove, .x = x, .y = y}; }
  InputQueue q;
};

TEST_F(Feed, NothingToFeed) {
  ImGui::GetIO().MouseWheel = 3;
  EXPECT_FALSE(q.feed());
  EXPECT_EQ(ImGui::GetIO().MouseWheel, 0);  // the wheel is per frame
}

TEST_F(Feed, PressAndReleaseTogetherTakeTwoFrames) {
  ImGuiIO& io = ImGui::GetIO();
  q.push(move(100, 50));
  q.push(button(0, true));
  q.push(move(110, 60));
  q.push(button(0, false));
  EXPECT_TRUE(q.feed());
  EXPECT_TRUE(io.MouseDown[0]);
  EXPECT_EQ(io.MousePos.x, 110);  // the move before the release is applied with the press
  EXPECT_FALSE(q.empty());
  EXPECT_TRUE(q.feed());
  EXPECT_FALSE(io.MouseDown[0]);
  EXPECT_TRUE(q.empty());
  EXPECT_FALSE(q.feed());
}

TEST_F(Feed, DifferentButtonsChangeInOneFrame) {
  ImGuiIO& io = ImGui::GetIO();
  q.push(button(0, true));
  q.push(button(1, true));
  EXPECT_TRUE(q.feed());
  EXPECT_TRUE(io.MouseDown[0]);
  EXPECT_TRUE(io.MouseDown[1]);
  EXPECT_TRUE(q.empty());
}

TEST_F(Feed, MovesAndScrolls) {
  ImGuiIO& io = ImGui::GetIO();
  q.push(move(10, 20));
  q.push(move(30.5, 40));
  q.push({.kind = InputEvent::Kind::kScroll, .x = 0.5, .y = 1});
  q.push({.kind = InputEvent::Kind::kScroll, .x = 0, .y = 2});
  EXPECT_TRUE(q.feed());
  EXPECT_EQ(io.MousePos.x, 30.5f);
  EXPECT_EQ(io.MousePos.y, 40.0f);
  EXPECT_EQ(io.MouseWheel, 3.0f);
  EXPECT_EQ(io.MouseWheelH, 0.5f);
  EXPECT_TRUE(q.empty());
}

TEST_F(Feed, KeysAndModifiers) {
  ImGuiIO& io = ImGui::GetIO();
  q.push(key(GLFW_KEY_LEFT_CONTROL, true));
  q.push(key(GLFW_KEY_Z, true));
  q.push(key(GLFW_KEY_Z, false));
  q.push(key(GLFW_KEY_LEFT_CONTROL, false));
  EXPECT_TRUE(q.feed());
  EXPECT_TRUE(io.KeysDown[GLFW_KEY_LEFT_CONTROL]);
  EXPECT_TRUE(io.KeysDown[GLFW_KEY_Z]);
  EXPECT_TRUE(io.KeyCtrl);
  EXPECT_FALSE(io.KeyShift);
  EXPECT_TRUE(q.feed());  // Z's release, then Ctrl's (a different key)
  EXPECT_FALSE(io.KeysDown[GLFW_KEY_Z]);
  EXPECT_FALSE(io.KeysDown[GLFW_KEY_LEFT_CONTROL]);
  EXPECT_FALSE(io.KeyCtrl);
  EXPECT_TRUE(q.empty());
  // A script's "key Z ctrl shift": the modifiers come with the event, not from held keys.
  q.push(key(GLFW_KEY_Z, true, GLFW_MOD_CONTROL | GLFW_MOD_SHIFT));
  EXPECT_TRUE(q.feed());
  EXPECT_TRUE(io.KeyCtrl);
  EXPECT_TRUE(io.KeyShift);
  EXPECT_FALSE(io.KeyAlt);
  EXPECT_EQ(io.KeyMap[ImGuiKey_Z], GLFW_KEY_Z);
}

TEST_F(Feed, Characters) {
  ImGuiIO& io = ImGui::GetIO();
  q.push({.kind = InputEvent::Kind::kChar, .code = 'h'});
  q.push({.kind = InputEvent::Kind::kChar, .code = 0x00e9});
  q.push({.kind = InputEvent::Kind::kChar, .code = 0});  // ignored, still consumed
  EXPECT_TRUE(q.feed());
  ASSERT_EQ(io.InputQueueCharacters.Size, 2);
  EXPECT_EQ(io.InputQueueCharacters[0], 'h');
  EXPECT_EQ(io.InputQueueCharacters[1], 0x00e9);
}

}  // namespace
}  // namespace avateer::annotator::gui

TEST(ParseScript, ButtonAndModifierWordsOnlyWhereTheyBelong) {
  using avateer::annotator::gui::parse_script;
  EXPECT_FALSE(parse_script("frames 3 left\n", "file.txt"));
  EXPECT_FALSE(parse_script("quit ctrl\n", "file.txt"));
  EXPECT_FALSE(parse_script("key Z left\n", "file.txt"));
  EXPECT_FALSE(parse_script("drag 1 2 3 4 shift\n", "file.txt"));
  EXPECT_TRUE(parse_script("drag 1 2 3 4 right\nclick_vertex 3 shift\nkey Z ctrl shift\n", "file.txt"));
}
