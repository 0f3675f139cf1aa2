// Key events for the GLFW window tests: sent to a window through its X display with XSendEvent,
// as the X server delivers a user's keystrokes (no XTest extension needed). Built with Xlib when
// its headers are installed (libx11-dev); otherwise kCanSendX11Keys is false and sending fails.
#pragma once

namespace avateer::render::testing {

extern const bool kCanSendX11Keys;

// Sends a key press (or release) to `glfw_window` (Device::native_window() of a kGlfwWindow
// Device) and waits until the X server has delivered it, so that the next poll_events() sees it.
// `keysym`: an X keysym name ("q", "Escape"). False when the key or the display is unknown.
bool send_x11_key(void* glfw_window, const char* keysym, bool press);

}  // namespace avateer::render::testing
