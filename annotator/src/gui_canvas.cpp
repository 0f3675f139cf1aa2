// Mouse and keys over the photo (app.h lists them): vertex drags with the falloff, the arcball,
// moving and scaling the template, zoom and pan, and the keyboard shortcuts.
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "avateer/blendshapes/projection.h"
#include "gui_app.h"
#include "gui_pose.h"

namespace avateer::annotator::gui {
namespace {

constexpr double kPickRadiusPx = 8;  // window pixels
constexpr double kKeyAngleDeg = 2;
constexpr double kKeyMovePx = 2;
constexpr double kKeyScale = 1.02;

Eigen::Vector2d mouse() {
  const ImVec2 m = ImGui::GetIO().MousePos;
  return {m.x, m.y};
}

bool inside(const View& v, const Eigen::Vector2d& p) {
  return p.x() >= v.origin.x() && p.y() >= v.origin.y() && p.x() < v.origin.x() + v.size.x() && p.y() < v.origin.y() + v.size.y();
}

}  // namespace

void App::handle_canvas() {
  ImGuiIO& io = ImGui::GetIO();
  const Eigen::Vector2d m = mouse();
  const bool editable = session && active_face < session->face_count();
  const bool over = inside(view, m) && !io.WantCaptureMouse;

  if (drag.kind == Drag::Kind::kNone) {
    hover = -1;
    if (over && editable) {
      auto v = pick_vertex(session->posed(active_face), view.to_image(m), kPickRadiusPx / view.zoom, style.show_hidden);
      if (v) hover = *v;
    }
  }
  if (over && io.MouseWheel != 0) {
    if (io.KeyCtrl && editable) {
      FaceEdit e = session->face(active_face);
      e.state.pose = scale_about(e.state.pose, std::pow(1.05, io.MouseWheel), pivot);
      // Wheel notches in quick succession are one undo step.
      if (clock - last_key_edit_time > 0.5 || last_key_edit != -2) session->begin_edit();
      last_key_edit = -2;
      last_key_edit_time = clock;
      set_active(e);
    } else {
      view.zoom_at(m, std::pow(1.15, io.MouseWheel));
    }
  }

  // A button goes down over the canvas: what it starts.
  if (over && drag.kind == Drag::Kind::kNone) {
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && editable) {
      drag.start = m;
      drag.base = session->face(active_face);
      drag.moved = false;
      if (hover >= 0 && io.KeyShift) {
        auto it = std::find(selection.begin(), selection.end(), hover);
        if (it == selection.end()) {
          selection.push_back(hover);
        } else {
          selection.erase(it);
        }
      } else if (hover >= 0) {
        if (std::find(selection.begin(), selection.end(), hover) == selection.end()) selection = {hover};
        drag.kind = Drag::Kind::kVertices;
        drag.vertices = selection;
      } else {
        drag.kind = Drag::Kind::kRotate;
        const Eigen::MatrixX3d centre = pivot.transpose();
        const face::Projection p = face::project(centre, drag.base.state.pose, drag.base.state.camera);
        drag.pivot_window = view.to_window(p.pixels.row(0).transpose());
        const Eigen::MatrixX2d& lm = session->posed(active_face).landmarks;
        double r = 1;
        for (Eigen::Index i = 0; i < lm.rows(); ++i) {
          r = std::max(r, (view.to_window(lm.row(i).transpose()) - drag.pivot_window).norm());
        }
        drag.radius_px = r;
      }
    } else if (ImGui::IsMouseClicked(ImGuiMouseButton_Right) && editable) {
      drag = {.kind = Drag::Kind::kTranslate, .start = m, .base = session->face(active_face)};
    } else if (ImGui::IsMouseClicked(ImGuiMouseButton_Middle)) {
      drag = {.kind = Drag::Kind::kPan, .start = m, .pan_start = view.pan};
    }
  }

  const int button = drag.kind == Drag::Kind::kTranslate ? 1 : drag.kind == Drag::Kind::kPan ? 2 : 0;
  if (drag.kind == Drag::Kind::kNone) return;
  if (!ImGui::IsMouseDown(button)) {
    drag = {};
    return;
  }
  const Eigen::Vector2d delta = m - drag.start;
  if (delta.squaredNorm() == 0 && !drag.moved) return;
  if (drag.kind == Drag::Kind::kPan) {
    view.pan = drag.pan_start + delta;
    return;
  }
  if (!editable) return;
  FaceEdit e = drag.base;
  if (drag.kind == Drag::Kind::kVertices) {
    auto moved = drag_vertices(tmpl, drag.base, drag.vertices, delta / view.zoom, drag_options);
    if (!moved) {
      say(moved.error().message());
      drag = {};
      return;
    }
    e = std::move(*moved);
  } else if (drag.kind == Drag::Kind::kRotate) {
    e.state.pose = rotate_about(drag.base.state.pose, arcball(drag.pivot_window, drag.radius_px, drag.start, m), pivot);
  } else if (drag.kind == Drag::Kind::kTranslate) {
    e.state.pose = translate_in_image(drag.base.state.pose, drag.base.state.camera, pivot, delta / view.zoom);
  }
  if (!drag.moved) session->begin_edit();  // one undo step per drag, taken when it first moves
  drag.moved = true;
  set_active(e);
}

void App::handle_keys() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  auto pressed = [](int key) { return ImGui::IsKeyPressed(key, true); };
  if (pressed(GLFW_KEY_F1)) show_help = !show_help;
  if (drag.kind != Drag::Kind::kNone) return;  // no undo, re-fit or photo switch in mid-drag
  if (io.KeyCtrl) {
    if (pressed(GLFW_KEY_Z) && session) {
      if (io.KeyShift ? session->redo() : session->undo()) {
        say(io.KeyShift ? "redo" : "undo");
      }
    }
    if (pressed(GLFW_KEY_Y) && session && session->redo()) say("redo");
    if (pressed(GLFW_KEY_S)) save_now();
    return;
  }
  int target = current;
  if (pressed(GLFW_KEY_PAGE_DOWN) || pressed(GLFW_KEY_N)) target = std::min(current + 1, static_cast<int>(photos.size()) - 1);
  if (pressed(GLFW_KEY_PAGE_UP) || pressed(GLFW_KEY_P)) target = std::max(current - 1, 0);
  if (target != current) open_photo(target);
  if (pressed(GLFW_KEY_TAB)) style.mode = static_cast<OverlayMode>((static_cast<int>(style.mode) + 1) % 3);
  if (pressed(GLFW_KEY_1)) style.mode = OverlayMode::kPoints;
  if (pressed(GLFW_KEY_2)) style.mode = OverlayMode::kWireframe;
  if (pressed(GLFW_KEY_3)) style.mode = OverlayMode::kSurface;
  if (pressed(GLFW_KEY_ESCAPE)) selection.clear();
  if (pressed(GLFW_KEY_A)) auto_fit_current();
  if (pressed(GLFW_KEY_F)) flip_current();
  if (!session || active_face >= session->face_count()) return;

  FaceEdit e = session->face(active_face);
  bool edit = false;
  const double rad = kKeyAngleDeg * std::numbers::pi / 180.0;
  auto turn = [&](const Eigen::Vector3d& axis, double angle) {
    e.state.pose = rotate_about(e.state.pose, Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)), pivot);
    edit = true;
  };
  auto move_by = [&](double dx, double dy) {
    e.state.pose = translate_in_image(e.state.pose, e.state.camera, pivot, {dx, dy});
    edit = true;
  };
  if (io.KeyShift) {
    if (pressed(GLFW_KEY_LEFT)) move_by(-kKeyMovePx / view.zoom, 0);
    if (pressed(GLFW_KEY_RIGHT)) move_by(kKeyMovePx / view.zoom, 0);
    if (pressed(GLFW_KEY_UP)) move_by(0, -kKeyMovePx / view.zoom);
    if (pressed(GLFW_KEY_DOWN)) move_by(0, kKeyMovePx / view.zoom);
  } else {
    if (pressed(GLFW_KEY_LEFT)) turn(Eigen::Vector3d::UnitY(), -rad);
    if (pressed(GLFW_KEY_RIGHT)) turn(Eigen::Vector3d::UnitY(), rad);
    if (pressed(GLFW_KEY_UP)) turn(Eigen::Vector3d::UnitX(), -rad);
    if (pressed(GLFW_KEY_DOWN)) turn(Eigen::Vector3d::UnitX(), rad);
  }
  if (pressed(GLFW_KEY_Q)) turn(Eigen::Vector3d::UnitZ(), rad);
  if (pressed(GLFW_KEY_E)) turn(Eigen::Vector3d::UnitZ(), -rad);
  if (pressed(GLFW_KEY_EQUAL) || pressed(GLFW_KEY_KP_ADD)) {
    e.state.pose = scale_about(e.state.pose, kKeyScale, pivot);
    edit = true;
  }
  if (pressed(GLFW_KEY_MINUS) || pressed(GLFW_KEY_KP_SUBTRACT)) {
    e.state.pose = scale_about(e.state.pose, 1.0 / kKeyScale, pivot);
    edit = true;
  }
  if (!selection.empty()) {
    if (pressed(GLFW_KEY_O)) {
      e = mark_visibility(e, selection, false);
      edit = true;
    }
    if (pressed(GLFW_KEY_V)) {
      e = mark_visibility(e, selection, true);
      edit = true;
    }
    if (pressed(GLFW_KEY_DELETE)) {
      e = clear_offsets(e, selection);
      edit = true;
    }
  }
  if (edit) {
    // A held key (or quick presses of one key) is one undo step.
    int key = -1;
    for (int k : {GLFW_KEY_LEFT, GLFW_KEY_RIGHT, GLFW_KEY_UP, GLFW_KEY_DOWN, GLFW_KEY_Q, GLFW_KEY_E, GLFW_KEY_EQUAL, GLFW_KEY_MINUS, GLFW_KEY_KP_ADD,
                  GLFW_KEY_KP_SUBTRACT}) {
      if (ImGui::IsKeyDown(k)) key = k;
    }
    if (key < 0 || key != last_key_edit || clock - last_key_edit_time > 0.5) session->begin_edit();
    last_key_edit = key;
    last_key_edit_time = clock;
    set_active(e);
  }
}

}  // namespace avateer::annotator::gui
