// Plays a script (app.h) into the window's input queue: each command becomes frames of raw events
// (move, press, release, keys), so scripted tests drive the window exactly as a mouse and keyboard do.
#include <GLFW/glfw3.h>

#include "gui_app.h"

namespace avateer::annotator::gui {
namespace {

using K = InputEvent::Kind;
constexpr int kDragSteps = 8;

InputEvent move(const Eigen::Vector2d& p) { return {.kind = K::kMouseMove, .x = p.x(), .y = p.y()}; }
InputEvent button(int b, bool down) { return {.kind = K::kMouseButton, .code = b, .down = down}; }
InputEvent key(int code, bool down) { return {.kind = K::kKey, .code = code, .down = down}; }

std::vector<int> modifier_keys(int mods) {
  std::vector<int> keys;
  if (mods & GLFW_MOD_CONTROL) keys.push_back(GLFW_KEY_LEFT_CONTROL);
  if (mods & GLFW_MOD_SHIFT) keys.push_back(GLFW_KEY_LEFT_SHIFT);
  if (mods & GLFW_MOD_ALT) keys.push_back(GLFW_KEY_LEFT_ALT);
  return keys;
}

}  // namespace

void App::script_frame(double now) {
  clock = now;
  if (wait_frames > 0) {
    --wait_frames;
    return;
  }
  if (!pending.empty()) {
    ScriptStep step = std::move(pending.front());
    pending.pop_front();
    for (const InputEvent& e : step.events) input.push(e);
    if (step.screenshot) screenshot_path = step.screenshot;
    if (step.quit) quit = true;
    wait_frames = std::max(0, step.frames_after - 1);
    return;
  }
  if (now < sleep_until) return;
  if (script_next >= script.size()) {
    quit = true;  // the script ran out
    return;
  }
  expand(script[script_next++]);
}

void App::expand(const ScriptCommand& c) {
  using C = ScriptCommand::Kind;
  auto step = [&](std::vector<InputEvent> events, int frames_after = 1) {
    pending.push_back({std::move(events), frames_after, std::nullopt, false});
  };
  auto drag_between = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, int which) {
    step({move(a)}, 2);
    step({button(which, true)}, 2);
    for (int i = 1; i <= kDragSteps; ++i) step({move(a + (b - a) * (static_cast<double>(i) / kDragSteps))});
    step({button(which, false)}, 2);
  };
  switch (c.kind) {
    case C::kFrames: wait_frames = static_cast<int>(c.numbers[0]); break;
    case C::kSleep: sleep_until = clock + c.numbers[0]; break;
    case C::kMove: step({move({c.numbers[0], c.numbers[1]})}); break;
    case C::kPress: step({button(c.button, true)}); break;
    case C::kRelease: step({button(c.button, false)}); break;
    case C::kScroll: step({{.kind = K::kScroll, .x = 0, .y = c.numbers[0]}}); break;
    case C::kKey: {
      const std::vector<int> mods = modifier_keys(c.mods);
      for (int m : mods) step({key(m, true)});
      step({key(c.key, true)});
      step({key(c.key, false)}, 2);
      for (int m : mods) step({key(m, false)});
      break;
    }
    case C::kType: {
      std::vector<InputEvent> chars;
      for (unsigned char ch : c.text) chars.push_back({.kind = K::kChar, .code = ch});
      step(chars);
      break;
    }
    case C::kDrag: drag_between({c.numbers[0], c.numbers[1]}, {c.numbers[2], c.numbers[3]}, c.button); break;
    case C::kClickItem: {
      const auto it = items.find(c.text);
      if (it == items.end()) {
        report.failed_expectations.push_back("line " + std::to_string(c.line) + ": no control '" + c.text + "' on screen");
        break;
      }
      const double fx = c.numbers.size() > 0 ? c.numbers[0] : 0.5, fy = c.numbers.size() > 1 ? c.numbers[1] : 0.5;
      const Eigen::Vector2d lo = it->second.first, hi = it->second.second;
      const Eigen::Vector2d p(lo.x() + fx * (hi.x() - lo.x()), lo.y() + fy * (hi.y() - lo.y()));
      step({move(p)}, 2);
      step({button(0, true)}, 2);
      step({button(0, false)}, 2);
      break;
    }
    case C::kDragVertex:
    case C::kClickVertex: {
      const int v = static_cast<int>(c.numbers[0]);
      if (!session || active_face >= session->face_count() || v >= tmpl.vertex_count()) {
        report.failed_expectations.push_back("line " + std::to_string(c.line) + ": no vertex " + std::to_string(v) + " on screen");
        break;
      }
      const Eigen::Vector2d p = view.to_window(session->posed(active_face).landmarks.row(v).transpose());
      if (c.kind == C::kDragVertex) {
        drag_between(p, p + Eigen::Vector2d(c.numbers[1], c.numbers[2]), c.button);
      } else {
        const std::vector<int> mods = modifier_keys(c.mods);
        for (int m : mods) step({key(m, true)});
        step({move(p)}, 2);
        step({button(0, true)}, 2);
        step({button(0, false)}, 2);
        for (int m : mods) step({key(m, false)});
      }
      break;
    }
    case C::kScreenshot: pending.push_back({{}, 2, c.text, false}); break;
    case C::kExpect: check_expectation(c); break;
    case C::kQuit: pending.push_back({{}, 1, std::nullopt, true}); break;
  }
}

void App::check_expectation(const ScriptCommand& c) {
  const double want = c.numbers[0];
  double got = -1;
  if (c.text == "image") {
    got = current;
  } else if (c.text == "faces") {
    got = session ? session->face_count() : 0;
  } else if (c.text == "offsets") {
    got = session && active_face < session->face_count() ? static_cast<double>(session->face(active_face).state.offsets.size()) : 0;
  } else if (c.text == "marks") {
    got = session && active_face < session->face_count() ? static_cast<double>(session->face(active_face).visibility_marks.size()) : 0;
  } else if (c.text == "dirty") {
    got = session && session->dirty() ? 1 : 0;
  } else if (c.text == "undo") {
    got = session && session->can_undo() ? 1 : 0;
  } else {
    report.failed_expectations.push_back("line " + std::to_string(c.line) + ": unknown expectation '" + c.text + "'");
    return;
  }
  if (got != want) {
    report.failed_expectations.push_back("line " + std::to_string(c.line) + ": expected " + c.text + " " + std::to_string(want) + ", found " +
                                         std::to_string(got));
  }
}

}  // namespace avateer::annotator::gui
