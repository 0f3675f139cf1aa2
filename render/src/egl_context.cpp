// The offscreen context: EGL on Mesa's surfaceless platform (EGL_MESA_platform_surfaceless), no
// display server and no window surface; it draws into a framebuffer object of the requested size.
#define EGL_NO_X11 1
#define MESA_EGL_NO_X11_HEADERS 1
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <string>

#include "gl.h"
#include "gl_context.h"

namespace avateer::render::detail {
namespace {

constexpr const char* kSource = "render::Device::create(kEglSurfaceless)";

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(e);
  }
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// EGL displays are process-wide: eglGetPlatformDisplay() hands the same EGLDisplay to every
// caller, and eglTerminate() would destroy the contexts of every Device still using it. So the
// Devices count themselves, and the last one out terminates. This count mirrors EGL's own
// process-wide state; it is the only such state in render besides the GLFW one.
struct DisplayUsers {
  std::mutex mutex;
  int count = 0;
};
DisplayUsers& display_users() {
  static DisplayUsers users;
  return users;
}

class EglSurfacelessContext final : public GlContext {
 public:
  ~EglSurfacelessContext() override {
    if (context_ != EGL_NO_CONTEXT) {
      if (make_current()) {
        if (fbo_) glDeleteFramebuffers(1, &fbo_);
        if (color_) glDeleteRenderbuffers(1, &color_);
        if (depth_) glDeleteRenderbuffers(1, &depth_);
      }
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display_, context_);
    }
    if (initialized_) {
      DisplayUsers& users = display_users();
      std::lock_guard<std::mutex> lock(users.mutex);
      if (--users.count == 0) eglTerminate(display_);
    }
  }

  Status init(const DeviceOptions& options) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!has_extension(client, "EGL_MESA_platform_surfaceless")) {
      return Error(ErrorKind::kUnsupported, kSource, "EGL_MESA_platform_surfaceless",
                   std::string("this EGL has no surfaceless platform (client extensions: ") + (client ? client : "none") + ")");
    }
    display_ = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) {
      return Error(ErrorKind::kUnsupported, kSource, "eglGetPlatformDisplay", egl_error_name(eglGetError()));
    }
    {
      DisplayUsers& users = display_users();
      std::lock_guard<std::mutex> lock(users.mutex);
      EGLint major = 0, minor = 0;
      if (!eglInitialize(display_, &major, &minor)) {
        return Error(ErrorKind::kUnsupported, kSource, "eglInitialize",
                     egl_error_name(eglGetError()) + " (no EGL device: is libegl-mesa0 installed?)");
      }
      ++users.count;
      initialized_ = true;
    }
    const char* exts = eglQueryString(display_, EGL_EXTENSIONS);
    if (!has_extension(exts, "EGL_KHR_surfaceless_context")) {
      return Error(ErrorKind::kUnsupported, kSource, "EGL_KHR_surfaceless_context", "the display cannot make a context current without a surface");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      return Error(ErrorKind::kUnsupported, kSource, "eglBindAPI(EGL_OPENGL_API)", egl_error_name(eglGetError()));
    }
    const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!eglChooseConfig(display_, config_attribs, &config, 1, &configs) || configs < 1) {
      if (!has_extension(exts, "EGL_KHR_no_config_context")) {
        return Error(ErrorKind::kUnsupported, kSource, "eglChooseConfig", "no config renders with desktop OpenGL");
      }
      config = EGL_NO_CONFIG_KHR;
    }
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attribs);
    if (context_ == EGL_NO_CONTEXT) {
      return Error(ErrorKind::kUnsupported, kSource, "eglCreateContext(OpenGL 3.3 core)", egl_error_name(eglGetError()));
    }
    if (Status s = make_current(); !s) return s;
    if (Status s = check_gl_version(kSource); !s) return s;
    return make_framebuffer(options.width, options.height);
  }

  Status make_current() override {
    if (eglGetCurrentContext() == context_) return Ok{};
    release_current_glfw_context();
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      return Error(ErrorKind::kUnsupported, "render::Device", "eglMakeCurrent", egl_error_name(eglGetError()));
    }
    return Ok{};
  }

  std::uint32_t framebuffer() const override { return fbo_; }
  std::uint32_t read_buffer() const override { return GL_COLOR_ATTACHMENT0; }
  Size framebuffer_size() const override { return size_; }

  Status resize(int width, int height) override {
    if (Status s = make_current(); !s) return s;
    return make_framebuffer(width, height);
  }

  Status swap_buffers() override {
    if (Status s = make_current(); !s) return s;
    glFlush();
    return Ok{};
  }
  void poll_events(double) override {}
  bool should_close() const override { return should_close_; }
  void set_should_close(bool value) override { should_close_ = value; }
  bool key_pressed(Key) override { return false; }
  void* native_window() const override { return nullptr; }

 private:
  // (Re)makes the framebuffer object: an RGBA8 colour and a 24-bit depth (+ 8-bit stencil) buffer.
  Status make_framebuffer(int width, int height) {
    GLint max_renderbuffer = 0;
    GLint max_viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_renderbuffer);
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
    const int limit = std::min<int>(max_renderbuffer, std::min(max_viewport[0], max_viewport[1]));
    if (width > limit || height > limit) {
      return Error(ErrorKind::kInvalid, "render::Device", "width, height",
                   "expected each at most " + std::to_string(limit) + " pixels (this GL's limit), found " + std::to_string(width) + " x " +
                       std::to_string(height));
    }
    if (!fbo_) glGenFramebuffers(1, &fbo_);
    if (!color_) glGenRenderbuffers(1, &color_);
    if (!depth_) glGenRenderbuffers(1, &depth_);
    glBindRenderbuffer(GL_RENDERBUFFER, color_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth_);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    const GLenum error = take_gl_error();
    if (status != GL_FRAMEBUFFER_COMPLETE || error != GL_NO_ERROR) {
      return Error(ErrorKind::kUnsupported, "render::Device", "framebuffer",
                   "could not make a " + std::to_string(width) + " x " + std::to_string(height) + " RGBA8 + depth framebuffer (status " +
                       std::to_string(status) + ", " + gl_error_name(error) + ")");
    }
    size_ = {width, height};
    return Ok{};
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  bool initialized_ = false;
  GLuint fbo_ = 0;
  GLuint color_ = 0;
  GLuint depth_ = 0;
  Size size_;
  bool should_close_ = false;
};

}  // namespace

void release_current_egl_context() {
  if (eglGetCurrentContext() != EGL_NO_CONTEXT) {
    eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
}

Status check_gl_version(const char* source) {
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) {
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return Error(ErrorKind::kUnsupported, source, "GL_VERSION",
                 std::string("expected OpenGL 3.3 core or newer, found ") + (version ? version : "no version"));
  }
  return Ok{};
}

Result<std::unique_ptr<GlContext>> create_egl_surfaceless_context(const DeviceOptions& options) {
  auto context = std::make_unique<EglSurfacelessContext>();
  if (Status s = context->init(options); !s) return s.error();
  return std::unique_ptr<GlContext>(std::move(context));
}

}  // namespace avateer::render::detail
