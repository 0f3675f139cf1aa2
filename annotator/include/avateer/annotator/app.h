// avateer/annotator/app.h — the annotator's window: pose and shape the face template over a photo
// and save its 500+ landmarks (the paper's Section 4, Fig. 6). GLFW + OpenGL 3.3 (render/) + Dear
// ImGui; the editing itself is annotator/edit_session.h.
//
//   avateer-annotate PHOTOS_DIR            (apps/annotate; this is what it calls)
//   Result<AppReport> r = run_app(default_template, {.input = "photos/"});
//
// The window: the photo list on the left (status todo / auto-fitted / edited / flipped), the
// controls on the right (pose fields, overlay mode and opacity, falloff and symmetric editing,
// blendshape sliders by group), the photo with the template over it in the middle. A photo with no
// annotation is auto-fitted when it is opened (dlib's 68 points or the --model's, then the
// template's Ceres fit) and the fit saved at once; the user refines it. Edits are saved every
// autosave_seconds, on every photo switch and on quit, and written to a recovery file every
// recovery_seconds (edit_session.h). F1 lists the keys (keyboard_help()).
//
// Mouse, over the photo:
//   left-drag on a vertex      move it (or the selection, if it is selected), with the falloff
//   shift+click on a vertex    add it to / remove it from the selection
//   left-drag elsewhere        rotate the template (arcball about the face's centre)
//   right-drag                 move the template in the image plane
//   ctrl+wheel                 scale the template
//   wheel / middle-drag        zoom / pan the view
//
// Scripts (--script FILE) drive the window with synthetic input, one command per line, through
// the same input queue as the keyboard and mouse ('#' starts a comment; "quoted" arguments may
// hold spaces; window coordinates in pixels, x right, y down):
//   frames N                   let N frames pass
//   sleep S                    let S seconds pass (frames go on)
//   move X Y | press B | release B | scroll DY      raw events; B is left, right or middle
//   key NAME [ctrl] [shift] [alt]                   press and release (names: gui key_code)
//   type TEXT                  characters, into the focused field
//   drag X0 Y0 X1 Y1 [B]       press at (X0, Y0), move in steps, release at (X1, Y1)
//   click_item LABEL [FX [FY]] click the control LABEL (a slider: its shape's name; pose fields:
//                              yaw pitch roll x y z scale; buttons by their text) at the point
//                              (FX, FY) of its box (a slider's or a field's frame, without the
//                              label), fractions, 0.5 0.5 by default
//   drag_vertex V DX DY [B]    drag the active face's vertex V by (DX, DY) window pixels
//   click_vertex V [shift]     click vertex V
//   screenshot PATH            save the next frame as a PNG (JPEG if PATH ends in .jpg)
//   expect WHAT N              check the state; a miss is listed in AppReport::failed_expectations.
//                              WHAT: image (index of the open photo), faces, offsets (of the active
//                              face), marks (visibility marks), dirty (0 or 1), undo (1 if there
//                              is a step to undo)
//   quit                       save and close
// The script ends the app when it runs out (as quit).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/annotator/edit_session.h"
#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::annotator {

struct AppOptions {
  std::filesystem::path input;                  // a folder of photos, or an avateer.dataset manifest
  std::optional<std::filesystem::path> model;   // sparse landmarks from this avateer model, not dlib
  std::optional<std::filesystem::path> script;  // synthetic input, see the file comment
  int width = 1400, height = 900;               // window size
  bool visible = true;                          // false: a hidden window (tests still render)
  SessionOptions session;                       // autosave and recovery intervals
  bool auto_fit = true;                         // auto-fit photos without an annotation on open
};

struct AppReport {
  int frames = 0;
  int photos = 0;                                // in the list
  double view_zoom = 1;                          // window pixels per photo pixel at the end
  std::vector<std::string> log;                  // what the status bar said, in order
  std::vector<std::string> failed_expectations;  // script `expect` lines that did not hold
};

// Opens the window and runs until it is closed (or the script ends). Fails when the input is not a
// folder or dataset, the script does not parse (naming its line), or no window can be made (no
// display: kUnsupported).
Result<AppReport> run_app(const face::FaceTemplate& t, const AppOptions& options);

// The number of commands in a script, or the error of its first bad line (for the fuzzer, and to
// check a script before opening a window).
Result<std::size_t> check_script(std::string_view text, const std::string& source);

// The shortcuts F1 shows: pairs of key and what it does.
std::vector<std::pair<std::string, std::string>> keyboard_help();

}  // namespace avateer::annotator
