// x11_keys.h. Xlib is included here only: it defines macros (Status, None, Bool) that would clash
// with avateer's names.
#include "x11_keys.h"

#ifdef AVATEER_TEST_X11_KEYS

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <X11/Xlib.h>

#include <cstring>

// GLFW's native access (glfw3native.h would need Xrandr's headers too).
extern "C" Display* glfwGetX11Display(void);
extern "C" Window glfwGetX11Window(GLFWwindow* window);

namespace avateer::render::testing {

const bool kCanSendX11Keys = true;

bool send_x11_key(void* glfw_window, const char* keysym, bool press) {
  Display* display = glfwGetX11Display();
  const Window window = glfwGetX11Window(static_cast<GLFWwindow*>(glfw_window));
  const KeySym sym = XStringToKeysym(keysym);
  if (display == nullptr || window == 0 || sym == NoSymbol) return false;
  XKeyEvent e;
  std::memset(&e, 0, sizeof e);
  e.type = press ? KeyPress : KeyRelease;
  e.display = display;
  e.window = window;
  e.root = DefaultRootWindow(display);
  e.same_screen = True;
  e.time = CurrentTime;
  e.keycode = XKeysymToKeycode(display, sym);
  if (e.keycode == 0) return false;
  if (XSendEvent(display, window, True, press ? KeyPressMask : KeyReleaseMask, reinterpret_cast<XEvent*>(&e)) == 0) return false;
  XSync(display, False);  // the server has handled the request: the event waits in our queue
  return true;
}

}  // namespace avateer::render::testing

#else

namespace avateer::render::testing {

const bool kCanSendX11Keys = false;

bool send_x11_key(void*, const char*, bool) { return false; }

}  // namespace avateer::render::testing

#endif
