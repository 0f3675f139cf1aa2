// The EGL surfaceless backend on a real GL (Mesa llvmpipe here): the context, clear and readback,
// the y convention of readback and viewports, shader errors, save_png, several devices, resizing.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "gl_fixture.h"
#include "testing.h"

namespace avateer::render {
namespace {

using render::testing::bgra;
using render::testing::bgra_at;
using render::testing::EglDeviceTest;
using render::testing::expect_rows;
using render::testing::rect;
using render::testing::rgba8;
using render::testing::top_half_triangle;

TEST_F(EglDeviceTest, MakesAnOpenGl33CoreContext) {
  EXPECT_EQ(device().backend(), Backend::kEglSurfaceless);
  EXPECT_EQ(device().framebuffer_size(), (Size{kWidth, kHeight}));
  EXPECT_EQ(device().native_window(), nullptr);
  EXPECT_FALSE(device().key_pressed(Key::kEscape));  // no keyboard offscreen
  const std::string d = device().description();
  EXPECT_FALSE(d.empty());
  EXPECT_NE(d.find("Core Profile"), std::string::npos) << d;
  EXPECT_EQ(device().stats().programs, 5u);  // the built-ins compiled and linked
}

TEST_F(EglDeviceTest, ClearReadsBackExactly) {
  ASSERT_TRUE(device().clear({.color = rgba8(10, 20, 30, 255)}));
  const cv::Mat bgra8 = read();
  ASSERT_EQ(bgra8.type(), CV_8UC4);
  ASSERT_EQ(bgra8.cols, kWidth);
  ASSERT_EQ(bgra8.rows, kHeight);
  expect_rows(bgra8, 0, kHeight, bgra(30, 20, 10, 255));

  ASSERT_TRUE(device().clear({.color = rgba8(200, 0, 99, 128)}));
  expect_rows(read(), 0, kHeight, bgra(99, 0, 200, 128));
  const cv::Mat bgr = device().read_pixels(PixelFormat::kBgr).value();
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(kHeight - 1, kWidth - 1), cv::Vec3b(99, 0, 200));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(99, 0, 200));
}

TEST_F(EglDeviceTest, TheTopHalfOfClipSpaceIsTheTopRowsOfTheImage) {
  // NDC y = +1 is the top of the picture; read_pixels() puts the top in row 0, although GL's own
  // row 0 is at the bottom. The triangle's edge at y = 0 lies between rows 23 and 24, half a pixel
  // from both rows' centres.
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(mesh(top_half_triangle()), BuiltinProgram::kUnlitColor, {.color = rgba8(255, 128, 0)});
  const cv::Mat image = read();
  expect_rows(image, 0, kHeight / 2, bgra(0, 128, 255));
  expect_rows(image, kHeight / 2, kHeight, bgra(0, 0, 0));
}

TEST_F(EglDeviceTest, ViewportsAreMeasuredFromTheTopRow) {
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  device().set_viewport({0, 0, kWidth / 2, kHeight / 2});  // the top-left quadrant
  draw(mesh(rect(-1, -1, 1, 1)), BuiltinProgram::kUnlitColor, {.color = rgba8(0, 255, 0)});
  const cv::Mat image = read();
  EXPECT_EQ(bgra_at(image, 8, 6), bgra(0, 255, 0));                             // top-left
  EXPECT_EQ(bgra_at(image, kWidth - 8, 6), bgra(0, 0, 0));                      // top-right
  EXPECT_EQ(bgra_at(image, 8, kHeight - 6), bgra(0, 0, 0));                     // bottom-left
  EXPECT_EQ(bgra_at(image, kWidth / 2 - 1, kHeight / 2 - 1), bgra(0, 255, 0));  // its last pixel
  EXPECT_EQ(bgra_at(image, kWidth / 2, kHeight / 2 - 1), bgra(0, 0, 0));
  EXPECT_EQ(bgra_at(image, kWidth / 2 - 1, kHeight / 2), bgra(0, 0, 0));
}

TEST_F(EglDeviceTest, AShaderCompileErrorCarriesTheInfoLog) {
  ProgramSource src = builtin_program_source(BuiltinProgram::kUnlitColor);
  src.name = "broken";
  src.fragment = "#version 330 core\nout vec4 frag_color;\nvoid main() { frag_color = vec4(1.0) + undeclared_thing; }\n";
  auto p = device().create_program(src);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(p.error().field(), "fragment shader");
  EXPECT_NE(p.error().source().find("broken"), std::string::npos) << p.error().message();
  // The driver's log names the offending identifier.
  EXPECT_NE(p.error().what().find("undeclared_thing"), std::string::npos) << p.error().message();
  EXPECT_EQ(device().stats().programs, 5u);

  src.fragment = builtin_program_source(BuiltinProgram::kUnlitColor).fragment;
  src.vertex = "#version 330 core\nvoid main() { gl_Position = vec4(0.0) }\n";  // missing ';'
  auto v = device().create_program(src);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().field(), "vertex shader");
  EXPECT_NE(v.error().what().find("error"), std::string::npos) << v.error().message();
}

TEST_F(EglDeviceTest, ALinkErrorCarriesTheInfoLog) {
  // Both stages compile, but they disagree on the type of v_shared.
  const ProgramSource src{"unlinkable",
                          "#version 330 core\nin vec3 a_position;\nout vec3 v_shared;\n"
                          "void main() { v_shared = a_position; gl_Position = vec4(a_position, 1.0); }\n",
                          "#version 330 core\nin vec4 v_shared;\nout vec4 frag_color;\n"
                          "void main() { frag_color = v_shared; }\n"};
  auto p = device().create_program(src);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().field(), "link");
  EXPECT_NE(p.error().what().find("v_shared"), std::string::npos) << p.error().message();
}

TEST_F(EglDeviceTest, AWrongAttributeLocationIsRefused) {
  ProgramSource src = builtin_program_source(BuiltinProgram::kTextured);
  src.name = "swapped";
  const std::string from = "layout(location = 2) in vec2 a_uv;";
  src.vertex.replace(src.vertex.find(from), from.size(), "layout(location = 1) in vec2 a_uv;");
  auto p = device().create_program(src);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().field(), "a_uv");
  EXPECT_NE(p.error().what().find("expected location 2, found 1"), std::string::npos) << p.error().message();
}

TEST_F(EglDeviceTest, CustomProgramsUseTheSharedInterface) {
  // A program that ignores u_color and paints its vertex colours' alpha as grey.
  const ProgramSource src{"alpha_as_grey",
                          "#version 330 core\nin vec3 a_position;\nin vec4 a_color;\nuniform mat4 u_mvp;\nout float v_a;\n"
                          "void main() { v_a = a_color.a; gl_Position = u_mvp * vec4(a_position, 1.0); }\n",
                          "#version 330 core\nin float v_a;\nout vec4 frag_color;\n"
                          "void main() { frag_color = vec4(v_a, v_a, v_a, 1.0); }\n"};
  const ProgramHandle p = device().create_program(src).value();
  MeshData quad = rect(-1, -1, 1, 1);
  quad.colors = VertexColors::Constant(4, 4, 51.0f / 255.0f);
  ASSERT_TRUE(device().clear());
  ASSERT_TRUE(device().draw(mesh(quad), p, {}));
  EXPECT_EQ(bgra_at(read(), kWidth / 2, kHeight / 2), bgra(51, 51, 51));
  ASSERT_TRUE(device().destroy(p));
}

TEST_F(EglDeviceTest, SavePngWritesWhatReadPixelsReturns) {
  avateer::testing::ScratchDir dir;
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 255)}));
  draw(mesh(top_half_triangle()), BuiltinProgram::kUnlitColor, {.color = rgba8(250, 200, 7)});
  const cv::Mat expected_bgr = device().read_pixels(PixelFormat::kBgr).value();
  ASSERT_TRUE(device().save_png(dir / "frame.png"));
  const cv::Mat bgr = cv::imread((dir / "frame.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  ASSERT_EQ(bgr.size(), expected_bgr.size());
  EXPECT_EQ(cv::norm(bgr, expected_bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(7, 200, 250));  // the top row is the triangle's

  ASSERT_TRUE(device().save_png(dir / "frame_alpha.png", PixelFormat::kBgra));
  const cv::Mat bgra8 = cv::imread((dir / "frame_alpha.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgra8.type(), CV_8UC4);
  EXPECT_EQ(cv::norm(bgra8, read(), cv::NORM_INF), 0.0);
}

TEST_F(EglDeviceTest, StaleHandlesAreRefusedAndTheFrameIsUntouched) {
  ASSERT_TRUE(device().clear({.color = rgba8(1, 2, 3)}));
  const MeshHandle m = mesh(rect(-1, -1, 1, 1));
  ASSERT_TRUE(device().destroy(m));
  const Status s = device().draw(m, device().builtin_program(BuiltinProgram::kUnlitColor), {});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().what().find("stale"), std::string::npos) << s.error().message();
  expect_rows(read(), 0, kHeight, bgra(3, 2, 1));
}

TEST_F(EglDeviceTest, TwoDevicesOnOneThreadKeepTheirOwnContexts) {
  const MeshHandle here = mesh(top_half_triangle());
  {
    auto second = Device::create({.backend = Backend::kEglSurfaceless, .width = 16, .height = 8});
    ASSERT_TRUE(second) << second.error().message();
    const MeshHandle there = second->create_mesh(rect(-1, -1, 1, 1)).value();
    ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
    ASSERT_TRUE(second->clear({.color = rgba8(0, 0, 90)}));
    draw(here, BuiltinProgram::kUnlitColor, {.color = rgba8(40, 0, 0)});
    ASSERT_TRUE(second->draw(there, second->builtin_program(BuiltinProgram::kUnlitColor), {.color = rgba8(0, 70, 0)}));
    const cv::Mat a = read();
    const cv::Mat b = second->read_pixels().value();
    EXPECT_EQ(b.size(), cv::Size(16, 8));
    expect_rows(b, 0, 8, bgra(0, 70, 0));
    expect_rows(a, 0, kHeight / 2, bgra(0, 0, 40));
    expect_rows(a, kHeight / 2, kHeight, bgra(0, 0, 0));
  }
  // Destroying one device leaves the other working (the EGL display is shared).
  ASSERT_TRUE(device().clear({.color = rgba8(5, 6, 7)}));
  draw(here, BuiltinProgram::kUnlitColor, {.color = rgba8(8, 8, 8)});
  const cv::Mat after = read();
  expect_rows(after, 0, kHeight / 2, bgra(8, 8, 8));
  expect_rows(after, kHeight / 2, kHeight, bgra(7, 6, 5));
}

TEST_F(EglDeviceTest, ResizeRemakesTheFramebuffer) {
  ASSERT_TRUE(device().resize(20, 30));
  EXPECT_EQ(device().framebuffer_size(), (Size{20, 30}));
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 0)}));
  draw(mesh(top_half_triangle()), BuiltinProgram::kUnlitColor, {.color = rgba8(9, 9, 9)});
  const cv::Mat image = read();
  ASSERT_EQ(image.size(), cv::Size(20, 30));
  expect_rows(image, 0, 15, bgra(9, 9, 9));
  expect_rows(image, 15, 30, bgra(0, 0, 0));
}

}  // namespace
}  // namespace avateer::render
