// render/src/gl_context.h — an OpenGL 3.3 core context and the framebuffer it draws into: an EGL
// surfaceless context with its own framebuffer object, or a GLFW window's default framebuffer.
#pragma once

#include <cstdint>
#include <memory>

#include "avateer/data_schema/result.h"
#include "avateer/render/device.h"

namespace avateer::render::detail {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes the context current on this thread unless it already is.
  virtual Status make_current() = 0;
  // The framebuffer to draw into and read from (0: the window's), and its colour buffer to read.
  virtual std::uint32_t framebuffer() const = 0;
  virtual std::uint32_t read_buffer() const = 0;  // a GLenum: GL_BACK or GL_COLOR_ATTACHMENT0
  virtual Size framebuffer_size() const = 0;
  virtual Status resize(int width, int height) = 0;
  virtual Status swap_buffers() = 0;
  virtual void poll_events(double wait_seconds) = 0;
  virtual bool should_close() const = 0;
  virtual void set_should_close(bool value) = 0;
  virtual bool key_pressed(Key key) = 0;  // false without a window
  virtual void* native_window() const = 0;
};

Result<std::unique_ptr<GlContext>> create_egl_surfaceless_context(const DeviceOptions& options);
Result<std::unique_ptr<GlContext>> create_glfw_context(const DeviceOptions& options);

// A thread may have only one current context across EGL and GLX (glvnd refuses a GLX
// make-current while an EGL context is current, and Xlib's default handler then exits the
// process). Each context releases the other API's current context before making itself current.
void release_current_egl_context();   // no-op when no EGL context is current on this thread
void release_current_glfw_context();  // no-op when GLFW is not in use or has no current context

// Checks that the current context is OpenGL 3.3 core or newer; `source` labels the error.
Status check_gl_version(const char* source);

}  // namespace avateer::render::detail
