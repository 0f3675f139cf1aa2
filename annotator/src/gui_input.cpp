#include "gui_input.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <array>
#include <charconv>
#include <cmath>
#include <set>

namespace avateer::annotator::gui {
namespace {

InputQueue* queue_of(GLFWwindow* w) { return static_cast<InputQueue*>(glfwGetWindowUserPointer(w)); }

void on_cursor(GLFWwindow* w, double x, double y) { queue_of(w)->push({.kind = InputEvent::Kind::kMouseMove, .x = x, .y = y}); }
void on_button(GLFWwindow* w, int button, int action, int) {
  if (button < 0 || button > 2) return;
  queue_of(w)->push({.kind = InputEvent::Kind::kMouseButton, .code = button, .down = action == GLFW_PRESS});
}
void on_scroll(GLFWwindow* w, double dx, double dy) { queue_of(w)->push({.kind = InputEvent::Kind::kScroll, .x = dx, .y = dy}); }
// Keys whose action repeats while held (turning, moving, scaling, paging); the others (flip,
// auto-fit, help, ...) act once per press.
bool repeats(int key) {
  switch (key) {
    case GLFW_KEY_LEFT:
    case GLFW_KEY_RIGHT:
    case GLFW_KEY_UP:
    case GLFW_KEY_DOWN:
    case GLFW_KEY_Q:
    case GLFW_KEY_E:
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_ADD:
    case GLFW_KEY_KP_SUBTRACT:
    case GLFW_KEY_PAGE_UP:
    case GLFW_KEY_PAGE_DOWN:
    case GLFW_KEY_BACKSPACE:
    case GLFW_KEY_DELETE: return true;
    default: return false;
  }
}

void on_key(GLFWwindow* w, int key, int, int action, int mods) {
  if (key < 0 || key >= 512 || action == GLFW_REPEAT) {
    if (action == GLFW_REPEAT && key >= 0 && key < 512 && repeats(key)) {  // held: release + press
      queue_of(w)->push({.kind = InputEvent::Kind::kKey, .code = key, .down = false, .mods = mods});
      queue_of(w)->push({.kind = InputEvent::Kind::kKey, .code = key, .down = true, .mods = mods});
    }
    return;
  }
  queue_of(w)->push({.kind = InputEvent::Kind::kKey, .code = key, .down = action == GLFW_PRESS, .mods = mods});
}
void on_char(GLFWwindow* w, unsigned int c) { queue_of(w)->push({.kind = InputEvent::Kind::kChar, .code = static_cast<int>(c)}); }

void set_mods_from_keys(ImGuiIO& io) {
  io.KeyCtrl = io.KeysDown[GLFW_KEY_LEFT_CONTROL] || io.KeysDown[GLFW_KEY_RIGHT_CONTROL];
  io.KeyShift = io.KeysDown[GLFW_KEY_LEFT_SHIFT] || io.KeysDown[GLFW_KEY_RIGHT_SHIFT];
  io.KeyAlt = io.KeysDown[GLFW_KEY_LEFT_ALT] || io.KeysDown[GLFW_KEY_RIGHT_ALT];
  io.KeySuper = io.KeysDown[GLFW_KEY_LEFT_SUPER] || io.KeysDown[GLFW_KEY_RIGHT_SUPER];
}

}  // namespace

void InputQueue::map_keys() {
  ImGuiIO& io = ImGui::GetIO();
  const std::array<std::pair<ImGuiKey, int>, 22> map = {{
      {ImGuiKey_Tab, GLFW_KEY_TAB},
      {ImGuiKey_LeftArrow, GLFW_KEY_LEFT},
      {ImGuiKey_RightArrow, GLFW_KEY_RIGHT},
      {ImGuiKey_UpArrow, GLFW_KEY_UP},
      {ImGuiKey_DownArrow, GLFW_KEY_DOWN},
      {ImGuiKey_PageUp, GLFW_KEY_PAGE_UP},
      {ImGuiKey_PageDown, GLFW_KEY_PAGE_DOWN},
      {ImGuiKey_Home, GLFW_KEY_HOME},
      {ImGuiKey_End, GLFW_KEY_END},
      {ImGuiKey_Insert, GLFW_KEY_INSERT},
      {ImGuiKey_Delete, GLFW_KEY_DELETE},
      {ImGuiKey_Backspace, GLFW_KEY_BACKSPACE},
      {ImGuiKey_Space, GLFW_KEY_SPACE},
      {ImGuiKey_Enter, GLFW_KEY_ENTER},
      {ImGuiKey_Escape, GLFW_KEY_ESCAPE},
      {ImGuiKey_KeyPadEnter, GLFW_KEY_KP_ENTER},
      {ImGuiKey_A, GLFW_KEY_A},
      {ImGuiKey_C, GLFW_KEY_C},
      {ImGuiKey_V, GLFW_KEY_V},
      {ImGuiKey_X, GLFW_KEY_X},
      {ImGuiKey_Y, GLFW_KEY_Y},
      {ImGuiKey_Z, GLFW_KEY_Z},
  }};
  for (const auto& [k, g] : map) io.KeyMap[k] = g;
}

bool InputQueue::feed() {
  ImGuiIO& io = ImGui::GetIO();
  io.MouseWheel = 0;
  io.MouseWheelH = 0;
  std::set<int> changed;  // buttons (0..2) and keys (100 + code) changed this frame
  bool any = false;
  while (!events_.empty()) {
    const InputEvent& e = events_.front();
    if (e.kind == InputEvent::Kind::kMouseButton) {
      if (changed.contains(e.code)) break;
      changed.insert(e.code);
      io.MouseDown[e.code] = e.down;
    } else if (e.kind == InputEvent::Kind::kKey) {
      if (changed.contains(100 + e.code)) break;
      changed.insert(100 + e.code);
      io.KeysDown[e.code] = e.down;
      set_mods_from_keys(io);
      // Modifiers given with the event (a script's "key Z ctrl") count for that key.
      if (e.mods & GLFW_MOD_CONTROL) io.KeyCtrl = true;
      if (e.mods & GLFW_MOD_SHIFT) io.KeyShift = true;
      if (e.mods & GLFW_MOD_ALT) io.KeyAlt = true;
    } else if (e.kind == InputEvent::Kind::kMouseMove) {
      io.MousePos = ImVec2(static_cast<float>(e.x), static_cast<float>(e.y));
    } else if (e.kind == InputEvent::Kind::kScroll) {
      io.MouseWheelH += static_cast<float>(e.x);
      io.MouseWheel += static_cast<float>(e.y);
    } else if (e.kind == InputEvent::Kind::kChar) {
      if (e.code > 0 && e.code < 0x10000) io.AddInputCharacter(static_cast<unsigned int>(e.code));
    }
    events_.pop_front();
    any = true;
  }
  return any;
}

void connect_window(void* window, InputQueue* queue) {
  auto* w = static_cast<GLFWwindow*>(window);
  glfwSetWindowUserPointer(w, queue);
  glfwSetCursorPosCallback(w, on_cursor);
  glfwSetMouseButtonCallback(w, on_button);
  glfwSetScrollCallback(w, on_scroll);
  glfwSetKeyCallback(w, on_key);
  glfwSetCharCallback(w, on_char);
}

int key_code(std::string_view name) {
  if (name.size() == 1 && name[0] >= 'A' && name[0] <= 'Z') return GLFW_KEY_A + (name[0] - 'A');
  if (name.size() == 1 && name[0] >= 'a' && name[0] <= 'z') return GLFW_KEY_A + (name[0] - 'a');
  if (name.size() == 1 && name[0] >= '0' && name[0] <= '9') return GLFW_KEY_0 + (name[0] - '0');
  if (name.size() >= 2 && name.size() <= 3 && (name[0] == 'F' || name[0] == 'f')) {
    int n = 0;
    auto [p, ec] = std::from_chars(name.data() + 1, name.data() + name.size(), n);
    if (ec == std::errc() && p == name.data() + name.size() && n >= 1 && n <= 12) return GLFW_KEY_F1 + n - 1;
  }
  static constexpr std::array<std::pair<std::string_view, int>, 14> named = {{
      {"Left", GLFW_KEY_LEFT},
      {"Right", GLFW_KEY_RIGHT},
      {"Up", GLFW_KEY_UP},
      {"Down", GLFW_KEY_DOWN},
      {"PageUp", GLFW_KEY_PAGE_UP},
      {"PageDown", GLFW_KEY_PAGE_DOWN},
      {"Tab", GLFW_KEY_TAB},
      {"Escape", GLFW_KEY_ESCAPE},
      {"Enter", GLFW_KEY_ENTER},
      {"Space", GLFW_KEY_SPACE},
      {"Delete", GLFW_KEY_DELETE},
      {"Plus", GLFW_KEY_EQUAL},
      {"Minus", GLFW_KEY_MINUS},
      {"Home", GLFW_KEY_HOME},
  }};
  for (const auto& [n, c] : named) {
    if (n == name) return c;
  }
  return -1;
}

}  // namespace avateer::annotator::gui
