// The annotator window's input: one queue of events, filled by the GLFW window's callbacks (a
// person at the keyboard) or by a script (annotator/app.h, --script), and fed to Dear ImGui once
// per frame. Both sources go through the same queue, so a scripted test drives exactly the code a
// person drives.
//
// Dear ImGui 1.86 (Debian 12) has no input queue of its own: it reads the state of each button and
// key once per frame. feed() therefore applies events in order and stops at the first one that
// would change a button or key already changed this frame, leaving it for the next frame, so that
// a press and release arriving together still make a click.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::annotator::gui {

// Window coordinates: pixels of the window's client area, x right, y down, (0, 0) top-left.
struct InputEvent {
  enum class Kind { kMouseMove, kMouseButton, kScroll, kKey, kChar };
  Kind kind = Kind::kMouseMove;
  double x = 0, y = 0;  // kMouseMove: the position; kScroll: the offsets
  int code = 0;         // kMouseButton: 0 left, 1 right, 2 middle; kKey: GLFW key; kChar: codepoint
  bool down = false;    // kMouseButton, kKey
  int mods = 0;         // kKey: GLFW_MOD_* bits
};

class InputQueue {
 public:
  void push(const InputEvent& e) { events_.push_back(e); }
  bool empty() const { return events_.empty(); }
  // Applies this frame's events to the current Dear ImGui context (see the file comment). True
  // when any event was applied (the user, or a script, did something).
  bool feed();
  // Sets io.KeyMap to GLFW key codes (once, after ImGui::CreateContext()).
  static void map_keys();

 private:
  std::deque<InputEvent> events_;
};

// Installs GLFW callbacks on `window` (a GLFWwindow*) that push into `queue`.
void connect_window(void* window, InputQueue* queue);

// --- Scripts -----------------------------------------------------------------------------------

struct ScriptCommand {
  enum class Kind {
    kFrames,       // frames N
    kSleep,        // sleep SECONDS
    kMove,         // move X Y
    kPress,        // press BUTTON
    kRelease,      // release BUTTON
    kScroll,       // scroll DY
    kKey,          // key NAME [ctrl] [shift] [alt]
    kType,         // type TEXT
    kDrag,         // drag X0 Y0 X1 Y1 [BUTTON]
    kClickItem,    // click_item LABEL [FX [FY]]
    kDragVertex,   // drag_vertex V DX DY [BUTTON]
    kClickVertex,  // click_vertex V [shift]
    kScreenshot,   // screenshot PATH
    kExpect,       // expect WHAT VALUE (a check the app reports on, see app.h)
    kQuit,         // quit
  };
  Kind kind = Kind::kFrames;
  std::vector<double> numbers;
  std::string text;  // LABEL, PATH, TEXT, key name, or expectation
  int button = 0;
  int mods = 0;  // GLFW_MOD_* for key / click_vertex
  int key = 0;   // GLFW key code for kKey
  int line = 0;  // 1-based line in the script
};

// Parses a script (format in app.h). Errors name `source`, the line and the token.
Result<std::vector<ScriptCommand>> parse_script(std::string_view text, const std::string& source);

// The GLFW key code of a key name ("A".."Z", "0".."9", "F1".."F12", "Left", "Right", "Up",
// "Down", "PageUp", "PageDown", "Tab", "Escape", "Enter", "Space", "Delete", "Plus", "Minus"), or -1.
int key_code(std::string_view name);

}  // namespace avateer::annotator::gui
