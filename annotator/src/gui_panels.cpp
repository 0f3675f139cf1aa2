// The annotator window's Dear ImGui panels: the photo list (left), the template's controls
// (right), the status bar and the F1 help.
#include <imgui.h>

#include <cstdio>

#include "avateer/data_schema/names.h"
#include "gui_app.h"
#include "gui_pose.h"

namespace avateer::annotator {

std::vector<std::pair<std::string, std::string>> keyboard_help() {
  return {
      {"F1", "show / hide this help"},
      {"PageDown / N", "next photo (saves this one)"},
      {"PageUp / P", "previous photo (saves this one)"},
      {"Ctrl+S", "save now (also every 30 s, on every switch and on quit)"},
      {"Ctrl+Z / Ctrl+Y", "undo / redo"},
      {"A", "auto-fit this photo again (undoable)"},
      {"F", "flip: write the mirrored photo and its annotation"},
      {"Tab / 1 2 3", "overlay: points, wireframe, surface"},
      {"Left Right / Up Down", "turn the template (yaw / pitch), 2 degrees"},
      {"Q / E", "roll the template, 2 degrees"},
      {"Shift+arrows", "move the template, 2 pixels"},
      {"Plus / Minus", "scale the template, 2%"},
      {"O / V", "mark the selected vertices occluded / visible"},
      {"Delete", "remove the offsets of the selected vertices"},
      {"Escape", "clear the selection"},
      {"Left-drag vertex", "move it (or the selection) with the falloff"},
      {"Shift+click vertex", "add to / remove from the selection"},
      {"Left-drag elsewhere", "rotate the template (arcball)"},
      {"Right-drag", "move the template"},
      {"Ctrl+wheel", "scale the template"},
      {"Wheel / middle-drag", "zoom / pan the photo"},
  };
}

namespace gui {
namespace {

constexpr float kListWidth = 250, kControlsWidth = 340, kStatusHeight = 26;
constexpr ImGuiWindowFlags kPanel =
    ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings;

ImVec4 colour_of(PhotoStatus s) {
  switch (s) {
    case PhotoStatus::kTodo: return {0.75f, 0.75f, 0.75f, 1};
    case PhotoStatus::kAutoFitted: return {0.55f, 0.8f, 1.0f, 1};
    case PhotoStatus::kEdited: return {0.45f, 1.0f, 0.5f, 1};
    case PhotoStatus::kFlipped: return {1.0f, 0.8f, 0.4f, 1};
  }
  return {1, 1, 1, 1};
}

}  // namespace

void App::remember_item(const std::string& label, bool frame_only) {
  const ImVec2 lo = ImGui::GetItemRectMin();
  ImVec2 hi = ImGui::GetItemRectMax();
  if (frame_only) hi.x = std::min(hi.x, lo.x + ImGui::CalcItemWidth());  // the slider, not its label
  items[label] = {Eigen::Vector2d(lo.x, lo.y), Eigen::Vector2d(hi.x, hi.y)};
}

void App::draw_panels() {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const float body = std::max(display.y - kStatusHeight, 1.0f);
  view.origin = Eigen::Vector2d(kListWidth, 0);
  view.size = Eigen::Vector2d(std::max(display.x - kListWidth - kControlsWidth, 1.0f), body);
  // Undo, redo and re-fits change the number of faces: keep the active one in range.
  if (session) active_face = std::clamp(active_face, 0, std::max(0, session->face_count() - 1));
  if (fit_pending && !photo_bgr.empty()) {
    view.fit(photo_bgr.cols, photo_bgr.rows);
    fit_pending = false;
  }

  // --- Photos ---
  ImGui::SetNextWindowPos({0, 0});
  ImGui::SetNextWindowSize({kListWidth, body});
  ImGui::Begin("Photos", nullptr, kPanel);
  if (ImGui::Button("Save")) save_now();
  remember_item("Save");
  ImGui::SameLine();
  if (ImGui::Button("Auto-fit")) auto_fit_current();
  remember_item("Auto-fit");
  ImGui::SameLine();
  if (ImGui::Button("Flip")) flip_current();
  remember_item("Flip");
  ImGui::SameLine();
  if (ImGui::Button("Add face")) add_face();
  remember_item("Add face");
  ImGui::Separator();
  ImGui::BeginChild("list");
  for (int i = 0; i < static_cast<int>(photos.size()); ++i) {
    const Photo& p = photos[static_cast<std::size_t>(i)];
    ImGui::PushID(i);
    ImGui::PushStyleColor(ImGuiCol_Text, colour_of(p.status));
    char label[512];
    std::snprintf(label, sizeof label, "%-11s %s", to_string(p.status), p.image.filename().string().c_str());
    if (ImGui::Selectable(label, i == current) && i != current) open_photo(i);
    ImGui::PopStyleColor();
    ImGui::PopID();
  }
  ImGui::EndChild();
  ImGui::End();

  // --- Template controls ---
  ImGui::SetNextWindowPos({display.x - kControlsWidth, 0});
  ImGui::SetNextWindowSize({kControlsWidth, body});
  ImGui::Begin("Template", nullptr, kPanel);
  const bool editable = session && active_face < session->face_count();
  if (session && session->face_count() > 1) {
    ImGui::SliderInt("face", &active_face, 0, session->face_count() - 1, "%d", ImGuiSliderFlags_AlwaysClamp);
    active_face = std::clamp(active_face, 0, session->face_count() - 1);
    remember_item("face", true);
  }
  int mode = static_cast<int>(style.mode);
  ImGui::RadioButton("points", &mode, 0);
  remember_item("points");
  ImGui::SameLine();
  ImGui::RadioButton("wireframe", &mode, 1);
  remember_item("wireframe");
  ImGui::SameLine();
  ImGui::RadioButton("surface", &mode, 2);
  remember_item("surface");
  style.mode = static_cast<OverlayMode>(mode);
  ImGui::SliderFloat("opacity", &style.opacity, 0.05f, 1.0f);
  remember_item("opacity", true);
  ImGui::Checkbox("show hidden vertices", &style.show_hidden);

  if (editable && ImGui::CollapsingHeader("Pose", ImGuiTreeNodeFlags_DefaultOpen)) {
    FaceEdit e = session->face(active_face);
    Euler eu = euler_of(e.state.pose.rotation);
    double values[7] = {
        eu.yaw, eu.pitch, eu.roll, e.state.pose.translation.x(), e.state.pose.translation.y(), e.state.pose.translation.z(), e.state.pose.scale};
    const char* names[7] = {"yaw", "pitch", "roll", "x", "y", "z", "scale"};
    const double t_step = template_width * 0.002, s_step = std::max(e.state.pose.scale * 0.002, 1e-9);
    const double steps[7] = {0.2, 0.2, 0.2, t_step, t_step, t_step, s_step};
    bool changed = false, turned = false;
    for (int i = 0; i < 7; ++i) {
      const bool c =
          ImGui::DragScalar(names[i], ImGuiDataType_Double, &values[i], static_cast<float>(steps[i]), nullptr, nullptr, i < 3 ? "%.2f deg" : "%.5g");
      remember_item(names[i], true);
      if (ImGui::IsItemActivated()) session->begin_edit();
      changed = changed || c;
      turned = turned || (c && i < 3);
    }
    if (changed && values[6] > 0) {
      // Only an angle field rebuilds the rotation (Euler angles are ambiguous near pitch +-90).
      if (turned) e.state.pose.rotation = rotation_of({values[0], values[1], values[2]});
      e.state.pose.translation = Eigen::Vector3d(values[3], values[4], values[5]);
      e.state.pose.scale = values[6];
      set_active(e);
    }
  }

  if (editable && ImGui::CollapsingHeader("Direct edits", ImGuiTreeNodeFlags_DefaultOpen)) {
    float pct = static_cast<float>(falloff_fraction * 100);
    if (ImGui::SliderFloat("falloff %", &pct, 0.0f, 40.0f, "%.1f%% of width")) falloff_fraction = pct / 100.0;
    remember_item("falloff", true);
    ImGui::Checkbox("symmetric", &drag_options.symmetric);
    remember_item("symmetric");
    ImGui::Text("%zu selected, %zu offsets, %zu marks", selection.size(), session->face(active_face).state.offsets.size(),
                session->face(active_face).visibility_marks.size());
    if (ImGui::Button("Occluded (O)") && !selection.empty()) {
      session->begin_edit();
      set_active(mark_visibility(session->face(active_face), selection, false));
    }
    ImGui::SameLine();
    if (ImGui::Button("Visible (V)") && !selection.empty()) {
      session->begin_edit();
      set_active(mark_visibility(session->face(active_face), selection, true));
    }
    ImGui::SameLine();
    if (ImGui::Button("Clear offsets")) {
      session->begin_edit();
      set_active(clear_offsets(session->face(active_face), selection));
    }
  }
  drag_options.radius = falloff_fraction * template_width;

  if (editable) {
    for (const ShapeGroupControls& g : shape_groups) {
      ImGui::PushID(g.label.c_str());
      const bool open =
          ImGui::CollapsingHeader(g.label.c_str(), g.group == schema::BlendshapeGroup::kExpression ? ImGuiTreeNodeFlags_DefaultOpen : 0);
      if (open) {
        if (ImGui::Button("Reset group")) {
          session->begin_edit();
          set_active(reset_group(tmpl, session->face(active_face), g.group));
        }
        remember_item("reset " + g.label);
        for (const ShapeControl& c : g.controls) {
          const schema::Side side = schema::blendshape_side(c.name);
          const std::string left_name = side == schema::Side::kRight && c.partner ? *c.partner : c.name;
          const bool linked = c.partner && !unlinked.contains(left_name);
          if (side == schema::Side::kRight && linked) continue;  // drawn with its left side
          ImGui::PushID(c.name.c_str());
          if (c.partner && side == schema::Side::kLeft) {
            bool link = linked;
            if (ImGui::Checkbox("##link", &link)) {
              if (link) {
                unlinked.erase(c.name);
              } else {
                unlinked.insert(c.name);
              }
            }
            remember_item("link " + c.name);
            if (ImGui::IsItemHovered()) ImGui::SetTooltip("link %s with %s", c.name.c_str(), c.partner->c_str());
            ImGui::SameLine();
          }
          const auto& weights = session->face(active_face).state.weights;
          const auto it = weights.find(c.name);
          float v = it == weights.end() ? 0.0f : static_cast<float>(it->second);
          const std::string label = linked ? c.name.substr(0, c.name.size() - 2) + " L+R" : c.name;
          const bool moved = ImGui::SliderFloat(label.c_str(), &v, static_cast<float>(c.lower), static_cast<float>(c.upper), "%.2f");
          remember_item(c.name, true);
          if (ImGui::IsItemActivated()) session->begin_edit();
          if (moved) set_active(set_weight(tmpl, session->face(active_face), c.name, v, linked));
          ImGui::PopID();
        }
      }
      ImGui::PopID();
    }
  }
  ImGui::End();

  // --- Status bar ---
  ImGui::SetNextWindowPos({0, body});
  ImGui::SetNextWindowSize({display.x, kStatusHeight});
  ImGui::Begin("##status", nullptr, kPanel | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  if (current >= 0) {
    const double secs = editable ? session->face(active_face).edit_seconds : 0;
    ImGui::Text("%d/%zu  %s  |  %d face(s)  |  edit %.0f s  |  %s  |  zoom %.0f%%  |  F1 help  |  %s", current + 1, photos.size(),
                to_string(photos[static_cast<std::size_t>(current)].status), session ? session->face_count() : 0, secs,
                session && session->dirty() ? "unsaved" : "saved", view.zoom * 100, status.c_str());
  } else {
    ImGui::Text("%s", status.c_str());
  }
  ImGui::End();

  if (show_help) {
    ImGui::SetNextWindowPos({kListWidth + 20, 20}, ImGuiCond_Appearing);
    ImGui::Begin("Keys (F1)", &show_help, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings);
    for (const auto& [k, what] : keyboard_help()) {
      ImGui::TextColored({1.0f, 0.85f, 0.4f, 1}, "%-22s", k.c_str());
      ImGui::SameLine(190);
      ImGui::TextUnformatted(what.c_str());
    }
    ImGui::End();
  }
}

}  // namespace gui
}  // namespace avateer::annotator
