// The window context: a GLFW window (GLX on X11) with an OpenGL 3.3 core context, drawing into its
// default framebuffer's back buffer.
#include "gl.h"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdio>
#include <mutex>
#include <string>

#include "gl_context.h"

namespace avateer::render::detail {
namespace {

constexpr const char* kSource = "render::Device::create(kGlfwWindow)";

// GLFW's last error, "GLFW error 0x10008: X11: The DISPLAY environment variable is missing".
std::string glfw_error() {
  const char* description = nullptr;
  const int code = glfwGetError(&description);
  if (code == GLFW_NO_ERROR) return "no GLFW error reported";
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%x", code);
  return std::string("GLFW error ") + hex + ": " + (description ? description : "(no description)");
}

// GLFW is process-wide (glfwInit / glfwTerminate), so the windows count themselves and the last one
// out terminates GLFW. This count mirrors GLFW's own process-wide state.
struct GlfwUsers {
  std::mutex mutex;
  int count = 0;
};
GlfwUsers& glfw_users() {
  static GlfwUsers users;
  return users;
}

class GlfwContext final : public GlContext {
 public:
  ~GlfwContext() override {
    if (window_) glfwDestroyWindow(window_);
    if (initialized_) {
      GlfwUsers& users = glfw_users();
      std::lock_guard<std::mutex> lock(users.mutex);
      if (--users.count == 0) glfwTerminate();
    }
  }

  Status init(const DeviceOptions& options) {
    {
      GlfwUsers& users = glfw_users();
      std::lock_guard<std::mutex> lock(users.mutex);
      if (users.count == 0) glfwGetError(nullptr);  // forget errors from before our time
      if (!glfwInit()) return Error(ErrorKind::kUnsupported, kSource, "glfwInit", glfw_error() + " (no display?)");
      ++users.count;
      initialized_ = true;
    }
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    glfwWindowHint(GLFW_STENCIL_BITS, 8);
    glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, options.window_visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_RESIZABLE, options.window_resizable ? GLFW_TRUE : GLFW_FALSE);
    release_current_egl_context();  // glfwCreateWindow makes the new context current for a moment
    window_ = glfwCreateWindow(options.width, options.height, options.window_title.c_str(), nullptr, nullptr);
    if (!window_) {
      return Error(ErrorKind::kUnsupported, kSource, "glfwCreateWindow(OpenGL 3.3 core)", glfw_error());
    }
    glfwMakeContextCurrent(window_);
    if (Status s = check_gl_version(kSource); !s) return s;
    glfwSwapInterval(options.vsync ? 1 : 0);
    return Ok{};
  }

  Status make_current() override {
    if (glfwGetCurrentContext() == window_) return Ok{};
    release_current_egl_context();
    glfwMakeContextCurrent(window_);
    return Ok{};
  }

  std::uint32_t framebuffer() const override { return 0; }
  std::uint32_t read_buffer() const override { return GL_BACK; }
  Size framebuffer_size() const override {
    Size s;
    glfwGetFramebufferSize(window_, &s.width, &s.height);
    return s;
  }
  Status resize(int width, int height) override {
    glfwSetWindowSize(window_, width, height);
    return Ok{};
  }
  Status swap_buffers() override {
    if (Status s = make_current(); !s) return s;
    glfwSwapBuffers(window_);
    return Ok{};
  }
  void poll_events(double wait_seconds) override {
    if (wait_seconds > 0.0) {
      glfwWaitEventsTimeout(wait_seconds);
    } else {
      glfwPollEvents();
    }
  }
  bool should_close() const override { return glfwWindowShouldClose(window_) == GLFW_TRUE; }
  void set_should_close(bool value) override { glfwSetWindowShouldClose(window_, value ? GLFW_TRUE : GLFW_FALSE); }
  bool key_pressed(Key key) override {
    if (!sticky_keys_) {  // from now on a key pressed and released between two polls reads as pressed once
      glfwSetInputMode(window_, GLFW_STICKY_KEYS, GLFW_TRUE);
      sticky_keys_ = true;
    }
    return glfwGetKey(window_, glfw_key(key)) == GLFW_PRESS;
  }
  void* native_window() const override { return window_; }

 private:
  static_assert(static_cast<int>(Key::kZ) - static_cast<int>(Key::kA) == GLFW_KEY_Z - GLFW_KEY_A, "Key's letters are contiguous, as GLFW's");
  static int glfw_key(Key key) {
    switch (key) {
      case Key::kEscape: return GLFW_KEY_ESCAPE;
      case Key::kEnter: return GLFW_KEY_ENTER;
      case Key::kSpace: return GLFW_KEY_SPACE;
      default: return GLFW_KEY_A + (static_cast<int>(key) - static_cast<int>(Key::kA));  // GLFW_KEY_A..Z are contiguous
    }
  }

  GLFWwindow* window_ = nullptr;
  bool initialized_ = false;
  bool sticky_keys_ = false;
};

}  // namespace

void release_current_glfw_context() {
  GlfwUsers& users = glfw_users();
  std::lock_guard<std::mutex> lock(users.mutex);
  if (users.count > 0 && glfwGetCurrentContext() != nullptr) glfwMakeContextCurrent(nullptr);
}

Result<std::unique_ptr<GlContext>> create_glfw_context(const DeviceOptions& options) {
  auto context = std::make_unique<GlfwContext>();
  if (Status s = context->init(options); !s) return s.error();
  return std::unique_ptr<GlContext>(std::move(context));
}

}  // namespace avateer::render::detail
