// The annotator window's state, shared by its parts: gui_app.cpp (the loop, photos, saving,
// scripts), gui_panels.cpp (the Dear ImGui panels) and gui_canvas.cpp (mouse and keys over the photo).
#pragma once

#include <Eigen/Core>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "avateer/annotator/app.h"
#include "avateer/annotator/auto_fit.h"
#include "avateer/annotator/edit_session.h"
#include "avateer/render/device.h"
#include "gui_input.h"
#include "gui_overlay.h"

namespace avateer::annotator::gui {

enum class PhotoStatus { kTodo, kAutoFitted, kEdited, kFlipped };
const char* to_string(PhotoStatus s);

// The window's picture as PNG, or JPEG (quality 88) when the path ends in .jpg / .jpeg; atomic.
Status save_screenshot(render::Device& device, const std::filesystem::path& path);

struct Photo {
  std::filesystem::path image;
  PhotoStatus status = PhotoStatus::kTodo;
};

// What the left mouse button (or the right) is doing since it went down over the canvas.
struct Drag {
  enum class Kind { kNone, kRotate, kTranslate, kVertices, kPan };
  Kind kind = Kind::kNone;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // window point where it began
  FaceEdit base;                                    // the face when it began
  std::vector<int> vertices;                        // kVertices
  Eigen::Vector2d pivot_window = Eigen::Vector2d::Zero();
  double radius_px = 1;  // kRotate: the arcball's radius
  Eigen::Vector2d pan_start = Eigen::Vector2d::Zero();
  bool moved = false;
};

// One frame's worth of scripted events, or an action to take.
struct ScriptStep {
  std::vector<InputEvent> events;
  int frames_after = 1;  // frames to let pass after it
  std::optional<std::string> screenshot;
  bool quit = false;
};

struct App {
  App(const face::FaceTemplate& t, const AppOptions& o, render::Device d);

  const face::FaceTemplate& tmpl;
  AppOptions options;
  render::Device device;
  Overlay overlay;
  InputQueue input;
  AppReport report;

  std::vector<Photo> photos;
  int current = -1;  // index into photos, -1 before the first is opened
  std::optional<EditSession> session;
  int active_face = 0;
  cv::Mat photo_bgr;
  std::unique_ptr<SparseSource> source;  // made on the first auto-fit

  View view;
  bool fit_pending = false;  // fit the view to the photo once the canvas has its size
  OverlayStyle style;
  DragOptions drag_options;
  double falloff_fraction = 0.08;  // of the template's width
  std::set<std::string> unlinked;  // one-sided shapes edited apart from their partner
  std::vector<int> selection;
  int hover = -1;
  Drag drag;
  bool show_help = false;
  std::string status;
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  // the template's centre (neutral centroid)
  std::vector<ShapeGroupControls> shape_groups;     // the sliders, from the template once
  // The posed geometry the overlay draws, per face: posed again only when the face's state
  // (pose, camera, weights, offsets) changes, not every frame.
  struct PosedCache {
    face::FaceState state;
    face::PosedFace posed;
  };
  std::vector<std::optional<PosedCache>> posed_cache;
  double template_width = 1;

  // Scripts.
  std::vector<ScriptCommand> script;
  std::size_t script_next = 0;
  std::deque<ScriptStep> pending;
  int wait_frames = 0;
  double sleep_until = 0;
  double clock = 0;  // seconds since the window opened, as of this frame
  std::optional<std::string> screenshot_path;
  bool quit = false;
  std::map<std::string, std::pair<Eigen::Vector2d, Eigen::Vector2d>> items;  // label -> window box

  double last_key_edit_time = -1;  // coalesces held keys / wheel notches into one undo step
  int last_key_edit = -1;

  // gui_app.cpp
  void say(const std::string& message);
  void open_photo(int index);
  void save_now();
  void flip_current();
  void auto_fit_current();
  void add_face();
  void refresh_status(int index);
  void script_frame(double now);
  void expand(const ScriptCommand& c);
  void check_expectation(const ScriptCommand& c);
  void set_active(const FaceEdit& e);            // session->set_face(active_face, e), errors to the status bar
  const face::PosedFace* posed_geometry(int k);  // face k's camera-space geometry (cached), or null

  // gui_panels.cpp
  void draw_panels();
  // The last ImGui item's box, for scripts; frame_only: a slider's or field's frame without its label.
  void remember_item(const std::string& label, bool frame_only = false);

  // gui_canvas.cpp
  void handle_canvas();
  void handle_keys();
};

}  // namespace avateer::annotator::gui
