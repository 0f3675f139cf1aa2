// avateer/annotator/edit_session.h — the editing model behind the annotator's window: one image's
// annotation as the user edits it, with direct vertex edits, visibility marks, linked one-sided
// shapes, undo and redo, edit-time accounting, autosave and crash recovery. No GL and no window:
// the GUI (annotator/app.h) calls it, and the tests drive it directly.
//
//   Result<EditSession> s = EditSession::open(tmpl, "photo.jpg", {});   // reads photo.avateer.json
//   s->begin_edit();                                                     // one undo step
//   FaceEdit e = drag_vertices(tmpl, s->face(0), {17}, {3.0, -2.0}, {.radius = 0.01}).value();
//   s->set_face(0, e);
//   s->tick(now_seconds, /*user_active=*/true);    // every frame: edit time, autosave, recovery
//   s->undo();
//   s->save();
//
// What is edited (FaceEdit) is what the user controls: pose, camera, blendshape weights, per-vertex
// offsets and visibility marks. The landmarks follow from it (to_annotated_face), so an offset
// survives any later change of pose or weights: it is a displacement in template units and
// template axes (data_schema/pose.h), added to the shaped template before posing.
//
// Files (beside the image, data_schema/annotation.h):
//   <stem>.avateer.json            the annotation; written by save(), atomically (temporary + rename)
//   <stem>.avateer.json.recovery   the unsaved state, an annotation of the same format, written
//                                  atomically by tick() at most every recovery_seconds while there
//                                  are unsaved edits; removed by save(), and by tick() once the
//                                  session is clean again (e.g. undone to the saved state). open()
//                                  prefers it when it is valid and its edits differ from the
//                                  annotation's (recovered() is then true): after a crash, at most
//                                  recovery_seconds of edits are lost.
//
// Conventions: image pixels x right, y down, 0-based (as the annotation); times in seconds on any
// monotonic clock the caller chooses (tick's `now`).
//
// Thread safety: none; one session per thread.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/blendshapes/posing.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/template_manifest.h"

namespace avateer::annotator {

// One face as the user controls it.
struct FaceEdit {
  face::FaceState state;                 // pose, camera, weights, offsets (sorted by vertex, unique)
  std::map<int, bool> visibility_marks;  // vertex -> forced visible (true) or occluded (false)
  std::optional<schema::FlipSource> flipped_from;
  schema::AnnotationOrigin origin = schema::AnnotationOrigin::kHuman;
  double edit_seconds = 0;  // seconds of human editing so far

  bool operator==(const FaceEdit& o) const;
};

// A saved face as an edit: the visibility marks are where the file's `visible` differs from the
// visibility pose_face() computes (default VisibilityOptions). Fails on a face that does not fit
// the template (vertex count, unknown weights, offsets out of range), naming the field.
Result<FaceEdit> edit_from_face(const face::FaceTemplate& t, const schema::AnnotatedFace& f);

// The face to save: landmarks and computed visibility from pose_face(), the marks applied over it.
Result<schema::AnnotatedFace> to_annotated_face(const face::FaceTemplate& t, const FaceEdit& e);

// --- Direct vertex edits -------------------------------------------------------------------------

struct DragOptions {
  // Falloff radius in template units; 0 moves only the dragged vertices. A vertex at distance d
  // (on the current shape, template space, to the nearest dragged vertex) moves by the weight
  // w(d) = (1 - (d / radius)^2)^2 for d < radius, 0 beyond: 1 at the dragged vertices, smooth to 0.
  double radius = 0;
  // Mirror the edit onto the partners (manifest symmetry): a partner's delta is the mirrored delta
  // (-dx, dy, dz) with the same falloff around it. A vertex on the midline keeps dx = 0 when
  // symmetric. Ignored where the template has no symmetry map.
  bool symmetric = false;
};

// Moves `vertices` (and their falloff neighbourhood) so that, posed, each dragged vertex moves by
// `image_delta` pixels in the image (x right, y down): the delta is converted at each dragged
// vertex's depth into the camera's image plane (pinhole: scaled by -z / f; weak perspective: by
// 1 / f; image y down is camera -y), then into template axes (R^T / scale), and added to the
// vertex offsets. Call it with
// the edit as it was when the drag began and the mouse's total displacement, so that a drag never
// drifts. Fails when `vertices` is empty or names a vertex out of range, when the radius is
// negative, or (pinhole) when a dragged vertex is at or behind the camera plane.
Result<FaceEdit> drag_vertices(const face::FaceTemplate& t, const FaceEdit& e, const std::vector<int>& vertices, const Eigen::Vector2d& image_delta,
                               const DragOptions& options = {});

// The vertices whose offsets are cleared get their template position back. Empty: all offsets.
FaceEdit clear_offsets(const FaceEdit& e, const std::vector<int>& vertices = {});

// Marks vertices visible (true) or occluded (false); nullopt removes their marks (back to the
// computed visibility).
FaceEdit mark_visibility(const FaceEdit& e, const std::vector<int>& vertices, std::optional<bool> visible);

// The vertex nearest to an image point among the posed landmarks, if one lies within
// max_distance_px. Vertices hidden by pose_face's visibility and not marked visible are skipped
// unless include_hidden.
std::optional<int> pick_vertex(const schema::AnnotatedFace& posed, const Eigen::Vector2d& image_point, double max_distance_px,
                               bool include_hidden = false);

// --- Blendshape controls (the sliders) -----------------------------------------------------------

struct ShapeControl {
  std::string name;                    // the blendshape, e.g. "AU12_L"
  std::optional<std::string> partner;  // the other side ("AU12_R") when the template has it
  double lower = 0, upper = 1;         // slider range: face::default_bounds of its group
};

struct ShapeGroupControls {
  schema::BlendshapeGroup group = schema::BlendshapeGroup::kExpression;
  std::string label;                   // "Anthropometric", "Expression (FACS AU)", "MPEG-4 FAP", "Caricature"
  std::vector<ShapeControl> controls;  // in manifest order
};

// Every blendshape of the template, grouped; groups in the order above, empty groups left out.
std::vector<ShapeGroupControls> shape_controls(const face::FaceTemplate& t);

// Sets a weight (clamped to the control's range); linked also sets the partner to the same value.
// A weight of 0 is erased from the map. Unknown names are ignored.
FaceEdit set_weight(const face::FaceTemplate& t, const FaceEdit& e, const std::string& name, double weight, bool linked);

// Every weight of the group back to 0.
FaceEdit reset_group(const face::FaceTemplate& t, const FaceEdit& e, schema::BlendshapeGroup group);

// --- The session -----------------------------------------------------------------------------------

struct SessionOptions {
  double autosave_seconds = 30;  // save() while dirty, at most this long after the last save
  double recovery_seconds = 2;   // write the recovery file while dirty, at most this often
  double idle_seconds = 10;      // tick() counts edit time only within this long of activity
  std::size_t max_undo = 200;    // undo steps kept
};

class EditSession {
 public:
  // Opens the image's session: reads the annotation at schema::annotation_path_for_image(image)
  // (or the recovery file, see the file comment). `annotation` (when given) starts a session from
  // that annotation instead, e.g. an auto-fit; it is unsaved (dirty) until save(). Fails when a
  // file exists but does not parse, naming it; a bad recovery file is ignored and reported by
  // recovery_note(). The session keeps a reference to `t`, which must outlive it.
  static Result<EditSession> open(const face::FaceTemplate& t, const std::filesystem::path& image, const SessionOptions& options = {},
                                  const std::optional<schema::Annotation>& annotation = std::nullopt);

  const std::filesystem::path& image_path() const;
  const std::filesystem::path& annotation_path() const;
  const std::filesystem::path& recovery_path() const;
  bool has_faces() const;                    // false: no annotation and none given, or one with no faces
  const schema::Annotation& header() const;  // image and template references (faces empty)
  int face_count() const;
  const FaceEdit& face(int k) const;  // k in [0, face_count())
  // The posed face k as it would be saved (cached; recomputed after a change).
  const schema::AnnotatedFace& posed(int k) const;

  // Starts one undoable step: the state now is what undo() returns to. Call it once when a drag,
  // slider move or key edit begins, then set_face() as often as the edit changes. The step is
  // taken (and redo cleared) only when set_face() first changes something; set_face() with an
  // unchanged face does nothing at all.
  void begin_edit();
  // Replaces face k (origin becomes kHuman; edit_seconds stays the session's: tick() owns edit
  // time, and undo/redo keep it). Fails when k is out of range or the edit does not fit the template.
  Status set_face(int k, const FaceEdit& e);
  // Replaces all faces (e.g. a fresh auto-fit), as one undo step of its own.
  Status set_annotation(const schema::Annotation& a);
  bool can_undo() const;
  bool can_redo() const;
  bool undo();  // false when there is nothing to undo
  bool redo();

  bool dirty() const;                        // edits not yet in the annotation file (edit time aside)
  bool edit_time_unsaved() const;            // the file's edit time lags the session's (save() on leaving)
  bool recovered() const;                    // open() took the recovery file
  const std::string& recovery_note() const;  // why a recovery file was ignored, or empty

  // Writes the annotation atomically, removes the recovery file, clears dirty.
  Status save();
  // Call every frame. Adds the time since the previous tick to the edit time of the face last
  // edited when the user was active within idle_seconds (user_active marks activity now); saves
  // when dirty (or only the edit time is unsaved) and autosave_seconds have passed since the last
  // save (or since open); writes the recovery file when dirty and recovery_seconds have passed
  // since it was last written, and removes it when the session is clean. Returns the error of a
  // failed write (the session stays dirty and tries again next time).
  Status tick(double now_seconds, bool user_active);

  EditSession(EditSession&&) noexcept;
  EditSession& operator=(EditSession&&) noexcept;
  ~EditSession();

  struct State;

 private:
  explicit EditSession(std::unique_ptr<State> s);
  std::unique_ptr<State> state_;
};

}  // namespace avateer::annotator
