// The GLFW window backend (label gui: needs an X display, e.g. `xvfb-run -a`): open a window,
// clear, draw, read back, swap, handle events and keys, close.
#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <thread>

#include "avateer/render/device.h"
#include "render_test_support.h"
#include "x11_keys.h"

namespace avateer::render {
namespace {

using render::testing::bgra;
using render::testing::bgra_at;
using render::testing::expect_rows;
using render::testing::rgba8;
using render::testing::top_half_triangle;

class GlfwWindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto made = Device::create({.backend = Backend::kGlfwWindow, .width = 96, .height = 64, .window_title = "avateer render test", .vsync = false});
    if (!made) {
      if (made.error().kind() == ErrorKind::kUnsupported) {
        GTEST_SKIP() << "no window with an OpenGL context can be opened here (run under xvfb-run): " << made.error().message();
      }
      FAIL() << made.error().message();
    }
    device_.emplace(std::move(made.value()));
  }

  Device& device() { return *device_; }
  std::optional<Device> device_;
};

TEST_F(GlfwWindowTest, OpensAWindowWithAnOpenGlContext) {
  EXPECT_EQ(device().backend(), Backend::kGlfwWindow);
  EXPECT_NE(device().native_window(), nullptr);  // a GLFWwindow*, for Dear ImGui
  EXPECT_NE(device().description().find("Core Profile"), std::string::npos) << device().description();
  EXPECT_EQ(device().framebuffer_size(), (Size{96, 64}));  // no HiDPI scaling on Xvfb
  EXPECT_FALSE(device().should_close());
}

TEST_F(GlfwWindowTest, ClearDrawReadBackAndSwap) {
  const MeshHandle tri = device().create_mesh(top_half_triangle()).value();
  for (int frame = 0; frame < 3; ++frame) {
    device().poll_events();
    const int shade = 40 * (frame + 1);
    ASSERT_TRUE(device().clear({.color = rgba8(0, 0, shade)}));
    ASSERT_TRUE(device().draw(tri, device().builtin_program(BuiltinProgram::kUnlitColor), {.color = rgba8(shade, 255, 0)}));
    auto image = device().read_pixels();  // before the swap: the back buffer
    ASSERT_TRUE(image) << image.error().message();
    ASSERT_EQ(image->size(), cv::Size(96, 64));
    expect_rows(*image, 0, 32, bgra(0, 255, shade));
    expect_rows(*image, 32, 64, bgra(shade, 0, 0));
    ASSERT_TRUE(device().swap_buffers());
  }
  EXPECT_EQ(device().stats().frames, 3u);
}

TEST_F(GlfwWindowTest, ShouldCloseCanBeRequestedAndTheLoopEnds) {
  int frames = 0;
  while (!device().should_close()) {
    device().poll_events();
    ASSERT_TRUE(device().clear());
    ASSERT_TRUE(device().swap_buffers());
    if (++frames == 5) device().set_should_close(true);
    ASSERT_LT(frames, 100);
  }
  EXPECT_EQ(frames, 5);
  device().set_should_close(false);
  EXPECT_FALSE(device().should_close());
  device_.reset();  // closes the window; GLFW terminates with the last one
}

TEST_F(GlfwWindowTest, KeysReadAsPressedWhileHeldAndATapOnce) {
  if (!render::testing::kCanSendX11Keys) GTEST_SKIP() << "built without Xlib's headers (libx11-dev): no key events to send";
  void* window = device().native_window();
  device().poll_events();
  EXPECT_FALSE(device().key_pressed(Key::kEscape));
  EXPECT_FALSE(device().key_pressed(Key::kQ));
  // A tap between two polls (pressed and released before the program looks): seen once.
  ASSERT_TRUE(render::testing::send_x11_key(window, "q", true));
  ASSERT_TRUE(render::testing::send_x11_key(window, "q", false));
  device().poll_events();
  EXPECT_TRUE(device().key_pressed(Key::kQ));
  EXPECT_FALSE(device().key_pressed(Key::kQ));
  EXPECT_FALSE(device().key_pressed(Key::kEscape));
  EXPECT_FALSE(device().key_pressed(Key::kA));
  // Held: pressed on every call, and once more after its release (it was down since the last call).
  ASSERT_TRUE(render::testing::send_x11_key(window, "Escape", true));
  device().poll_events();
  EXPECT_TRUE(device().key_pressed(Key::kEscape));
  EXPECT_TRUE(device().key_pressed(Key::kEscape));
  ASSERT_TRUE(render::testing::send_x11_key(window, "Escape", false));
  device().poll_events();
  EXPECT_TRUE(device().key_pressed(Key::kEscape));
  EXPECT_FALSE(device().key_pressed(Key::kEscape));
  EXPECT_FALSE(device().should_close());  // keys do not close the window by themselves
}

TEST_F(GlfwWindowTest, ResizeChangesTheFramebuffer) {
  ASSERT_TRUE(device().resize(50, 40));
  // The window system grants the size asynchronously: give it up to two seconds.
  for (int i = 0; i < 200 && device().framebuffer_size() != Size{50, 40}; ++i) {
    device().wait_events(0.01);
  }
  ASSERT_EQ(device().framebuffer_size(), (Size{50, 40}));
  ASSERT_TRUE(device().clear({.color = rgba8(3, 4, 5)}));
  auto image = device().read_pixels(PixelFormat::kBgr);
  ASSERT_TRUE(image) << image.error().message();
  EXPECT_EQ(image->size(), cv::Size(50, 40));
  EXPECT_EQ(image->at<cv::Vec3b>(39, 49), cv::Vec3b(5, 4, 3));
}

TEST_F(GlfwWindowTest, TwoWindowsAtOnce) {
  {
    auto second = Device::create({.backend = Backend::kGlfwWindow, .width = 32, .height = 24, .vsync = false});
    ASSERT_TRUE(second) << second.error().message();
    ASSERT_TRUE(device().clear({.color = rgba8(10, 0, 0)}));
    ASSERT_TRUE(second->clear({.color = rgba8(0, 20, 0)}));
    EXPECT_EQ(bgra_at(device().read_pixels().value(), 5, 5), bgra(0, 0, 10));
    EXPECT_EQ(bgra_at(second->read_pixels().value(), 5, 5), bgra(0, 20, 0));
  }  // closes the second window only
  ASSERT_TRUE(device().clear({.color = rgba8(0, 0, 30)}));
  EXPECT_EQ(bgra_at(device().read_pixels().value(), 5, 5), bgra(30, 0, 0));
}

TEST_F(GlfwWindowTest, AWindowAndAnOffscreenDeviceShareAThread) {
  // EGL and GLX contexts cannot both be current on one thread; each Device switches its own in.
  auto offscreen = Device::create({.backend = Backend::kEglSurfaceless, .width = 8, .height = 8});
  ASSERT_TRUE(offscreen) << offscreen.error().message();
  const MeshHandle tri_window = device().create_mesh(top_half_triangle()).value();
  const MeshHandle tri_offscreen = offscreen->create_mesh(top_half_triangle()).value();
  for (int frame = 0; frame < 3; ++frame) {
    ASSERT_TRUE(device().clear({.color = rgba8(0, 50, 0)}));
    ASSERT_TRUE(offscreen->clear({.color = rgba8(0, 0, 60)}));
    ASSERT_TRUE(device().draw(tri_window, device().builtin_program(BuiltinProgram::kUnlitColor), {}));
    ASSERT_TRUE(offscreen->draw(tri_offscreen, offscreen->builtin_program(BuiltinProgram::kUnlitColor), {}));
    const cv::Mat window_image = device().read_pixels().value();
    const cv::Mat offscreen_image = offscreen->read_pixels().value();
    expect_rows(window_image, 0, 32, bgra(255, 255, 255));
    expect_rows(window_image, 32, 64, bgra(0, 50, 0));
    expect_rows(offscreen_image, 0, 4, bgra(255, 255, 255));
    expect_rows(offscreen_image, 4, 8, bgra(60, 0, 0));
    ASSERT_TRUE(device().swap_buffers());
  }
}

}  // namespace
}  // namespace avateer::render
