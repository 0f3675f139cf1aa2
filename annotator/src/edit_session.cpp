// EditSession (edit_session.h): one image's annotation under edit, with undo, autosave and crash
// recovery.
//
// Choices the header leaves open, and what this file does:
// - Undo is a stack of snapshots (header + faces). begin_edit() pushes the current state and
//   clears redo; it pushes nothing when the state has not changed since the last snapshot, so a
//   click that edits nothing leaves no empty step. At most max_undo snapshots are kept (the oldest
//   goes first).
// - Edit time is not undoable and is not an edit: undo/redo keep each face's edit_seconds,
//   set_face() keeps the session's edit_seconds for the face (the edit's own value is ignored, so a
//   drag that set_face()s the edit it began with does not roll the clock back), and edit time
//   alone does not make the session dirty; it is written with the next save.
// - dirty() compares the state with the one last saved (or read from the annotation file), edit
//   time aside: undoing back to the saved state makes the session clean again. A session started
//   from a given annotation, or from the recovery file, has no saved state and is dirty until save().
// - tick(): the edit time added is the part of (previous tick, now] within idle_seconds of the last
//   activity, at most idle_seconds per tick (a suspended machine does not count). The first tick
//   only starts the clocks: autosave counts from it. A failed write is retried when its interval
//   has passed again, not on every frame.
// - open(): a given annotation takes precedence over both files (the recovery file is then not
//   read, and the next recovery write replaces it). A recovery file that is valid but identical
//   to the annotation file is not taken (recovered() false) and is left for save() to remove.
//   A corrupt annotation file fails open() even when a recovery file exists: the annotation is
//   always written atomically, so a bad one did not come from a crash and the user must see it.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <system_error>

#include "avateer/annotator/edit_session.h"
#include "avateer/data_schema/check.h"

namespace fs = std::filesystem;

namespace avateer::annotator {
namespace {

struct Snapshot {
  bool has_annotation = false;
  schema::Annotation header;  // faces empty
  std::vector<FaceEdit> faces;
};

// Equal edits, edit time aside.
bool same_content(const Snapshot& a, const Snapshot& b) {
  if (a.has_annotation != b.has_annotation || !(a.header == b.header) || a.faces.size() != b.faces.size()) return false;
  for (std::size_t k = 0; k < a.faces.size(); ++k) {
    FaceEdit x = a.faces[k];
    x.edit_seconds = b.faces[k].edit_seconds;
    if (!(x == b.faces[k])) return false;
  }
  return true;
}

// The annotation as a snapshot: validated, for template t, each face as an edit. Errors name
// `source` and the field (faces[k]...).
Result<Snapshot> snapshot_of(const face::FaceTemplate& t, const schema::Annotation& a, const std::string& source) {
  if (Status s = schema::validate(a); !s) return s.error().with_source(source);
  if (a.template_ref.vertex_count != t.vertex_count()) {
    return Error(ErrorKind::kInvalid, source, "template.vertex_count",
                 "expected " + std::to_string(t.vertex_count()) + " (template \"" + t.manifest.id + "\"), found " +
                     std::to_string(a.template_ref.vertex_count));
  }
  if (a.template_ref.id != t.manifest.id) {
    return Error(ErrorKind::kInvalid, source, "template.id", "expected \"" + t.manifest.id + "\", found \"" + a.template_ref.id + "\"");
  }
  Snapshot s;
  s.has_annotation = true;
  s.header = a;
  s.header.faces.clear();
  for (std::size_t k = 0; k < a.faces.size(); ++k) {
    auto e = edit_from_face(t, a.faces[k]);
    if (!e) return Error(e.error().kind(), source, "faces[" + std::to_string(k) + "]." + e.error().field(), e.error().what());
    s.faces.push_back(std::move(e).value());
  }
  return s;
}

}  // namespace

struct EditSession::State {
  const face::FaceTemplate* t = nullptr;
  SessionOptions options;
  fs::path image, annotation, recovery;

  Snapshot current;
  std::vector<schema::AnnotatedFace> posed;  // current.faces posed, as saved
  std::deque<Snapshot> undo, redo;
  std::optional<Snapshot> saved;  // what the annotation file holds, when known

  bool recovered = false;
  std::string recovery_note;
  int last_edited = 0;
  bool recovery_stale = true;       // edits since the recovery file was last written
  bool recovery_on_disk = false;    // a recovery file exists (read at open, or written)
  std::optional<Snapshot> pending;  // begin_edit()'s state, pushed by the first change

  std::optional<double> last_tick, last_active, last_save, last_recovery;

  void repose() {
    posed.clear();
    for (std::size_t k = 0; k < current.faces.size(); ++k) {
      // Every snapshot was accepted by to_annotated_face() when it was made.
      posed.push_back(to_annotated_face(*t, current.faces[k]).value());
    }
  }

  // Makes `s` current, keeping the edit time of the faces it shares with the state it replaces.
  void restore(Snapshot s) {
    for (std::size_t k = 0; k < std::min(s.faces.size(), current.faces.size()); ++k) s.faces[k].edit_seconds = current.faces[k].edit_seconds;
    current = std::move(s);
    repose();
    recovery_stale = true;
  }

  // One undo step of `before`; a step that changes nothing is not kept. Redo goes: a new edit
  // was made.
  void push_undo(const Snapshot& before) {
    redo.clear();
    if (!undo.empty() && same_content(undo.back(), before)) return;
    undo.push_back(before);
    while (undo.size() > options.max_undo) undo.pop_front();
  }

  // The edit time of the file lags the session's (time alone does not make the session dirty).
  bool time_unsaved() const {
    if (!current.has_annotation || !saved || saved->faces.size() != current.faces.size()) return false;
    for (std::size_t k = 0; k < current.faces.size(); ++k) {
      if (current.faces[k].edit_seconds != saved->faces[k].edit_seconds) return true;
    }
    return false;
  }

  bool dirty() const { return current.has_annotation && (!saved || !same_content(current, *saved)); }

  schema::Annotation annotation_now() const {
    schema::Annotation a = current.header;
    a.faces = posed;
    return a;
  }
};

EditSession::EditSession(std::unique_ptr<State> s) : state_(std::move(s)) {}
EditSession::EditSession(EditSession&&) noexcept = default;
EditSession& EditSession::operator=(EditSession&&) noexcept = default;
EditSession::~EditSession() = default;

Result<EditSession> EditSession::open(const face::FaceTemplate& t, const fs::path& image, const SessionOptions& options,
                                      const std::optional<schema::Annotation>& annotation) {
  auto s = std::make_unique<State>();
  s->t = &t;
  s->options = options;
  s->image = image;
  s->annotation = schema::annotation_path_for_image(image);
  s->recovery = s->annotation;
  s->recovery += ".recovery";
  s->current.header.image.path = image.filename().string();
  s->current.header.template_ref = {t.manifest.id, t.vertex_count()};

  std::error_code ec;
  if (annotation) {
    auto given = snapshot_of(t, *annotation, "annotation given for " + image.string());
    if (!given) return given.error();
    s->current = std::move(given).value();
  } else {
    if (fs::exists(s->annotation, ec)) {
      auto file = schema::read_annotation(s->annotation);
      if (!file) return file.error().with_source(s->annotation.string());
      auto snap = snapshot_of(t, *file, s->annotation.string());
      if (!snap) return snap.error();
      s->current = *snap;
      s->saved = std::move(snap).value();
    }
    if (fs::exists(s->recovery, ec)) {
      auto rec = schema::read_annotation(s->recovery);
      if (!rec) {
        s->recovery_note = "ignored the recovery file: " + rec.error().with_source(s->recovery.string()).message();
      } else if (auto snap = snapshot_of(t, *rec, s->recovery.string()); !snap) {
        s->recovery_note = "ignored the recovery file: " + snap.error().message();
      } else if (!s->saved || !same_content(*snap, *s->saved)) {
        s->current = std::move(snap).value();
        s->recovered = true;
      }
      s->recovery_on_disk = true;  // taken or not, removed once the session is clean
    }
  }
  s->repose();
  return EditSession(std::move(s));
}

const fs::path& EditSession::image_path() const { return state_->image; }
const fs::path& EditSession::annotation_path() const { return state_->annotation; }
const fs::path& EditSession::recovery_path() const { return state_->recovery; }
bool EditSession::has_faces() const { return !state_->current.faces.empty(); }
const schema::Annotation& EditSession::header() const { return state_->current.header; }
int EditSession::face_count() const { return static_cast<int>(state_->current.faces.size()); }

const FaceEdit& EditSession::face(int k) const {
  AVATEER_CHECK(k >= 0 && k < face_count()) << "avateer::annotator::EditSession::face: face " << k << " is outside 0.." << face_count() - 1;
  return state_->current.faces[k];
}

const schema::AnnotatedFace& EditSession::posed(int k) const {
  AVATEER_CHECK(k >= 0 && k < face_count()) << "avateer::annotator::EditSession::posed: face " << k << " is outside 0.." << face_count() - 1;
  return state_->posed[k];
}

void EditSession::begin_edit() { state_->pending = state_->current; }

Status EditSession::set_face(int k, const FaceEdit& e) {
  State& s = *state_;
  const std::string field = "faces[" + std::to_string(k) + "]";
  if (k < 0 || k >= face_count()) {
    return Error(ErrorKind::kInvalid, s.annotation.string(), field, "no such face: the annotation has " + std::to_string(face_count()));
  }
  FaceEdit edit = e;
  edit.edit_seconds = s.current.faces[k].edit_seconds;
  FaceEdit unchanged = edit;
  unchanged.origin = s.current.faces[k].origin;
  if (unchanged == s.current.faces[k]) return Ok{};  // nothing changes: no undo step, not dirty
  edit.origin = schema::AnnotationOrigin::kHuman;
  auto posed = to_annotated_face(*s.t, edit);
  if (!posed) return Error(posed.error().kind(), s.annotation.string(), field + "." + posed.error().field(), posed.error().what());
  if (s.pending) {
    s.push_undo(*s.pending);
    s.pending.reset();
  }
  s.current.faces[k] = std::move(edit);
  s.posed[k] = std::move(posed).value();
  s.last_edited = k;
  s.recovery_stale = true;
  return Ok{};
}

Status EditSession::set_annotation(const schema::Annotation& a) {
  State& s = *state_;
  auto snap = snapshot_of(*s.t, a, "annotation given for " + s.image.string());
  if (!snap) return snap.error();
  s.pending.reset();
  s.push_undo(s.current);
  // The faces keep their edit time by index (a re-fit does not undo the time spent).
  for (std::size_t k = 0; k < std::min(snap->faces.size(), s.current.faces.size()); ++k) {
    snap->faces[k].edit_seconds = std::max(snap->faces[k].edit_seconds, s.current.faces[k].edit_seconds);
  }
  s.current = std::move(snap).value();
  s.repose();
  s.last_edited = 0;
  s.recovery_stale = true;
  return Ok{};
}

bool EditSession::can_undo() const {
  const State& s = *state_;
  return std::any_of(s.undo.begin(), s.undo.end(), [&](const Snapshot& u) { return !same_content(u, s.current); });
}

bool EditSession::can_redo() const { return !state_->redo.empty(); }

bool EditSession::undo() {
  State& s = *state_;
  s.pending.reset();
  while (!s.undo.empty() && same_content(s.undo.back(), s.current)) s.undo.pop_back();  // empty steps
  if (s.undo.empty()) return false;
  s.redo.push_back(s.current);
  Snapshot back = std::move(s.undo.back());
  s.undo.pop_back();
  s.restore(std::move(back));
  return true;
}

bool EditSession::redo() {
  State& s = *state_;
  s.pending.reset();
  if (s.redo.empty()) return false;
  s.undo.push_back(s.current);
  Snapshot next = std::move(s.redo.back());
  s.redo.pop_back();
  s.restore(std::move(next));
  return true;
}

bool EditSession::dirty() const { return state_->dirty(); }
bool EditSession::edit_time_unsaved() const { return state_->time_unsaved(); }
bool EditSession::recovered() const { return state_->recovered; }
const std::string& EditSession::recovery_note() const { return state_->recovery_note; }

Status EditSession::save() {
  State& s = *state_;
  if (!s.current.has_annotation) {
    return Error(ErrorKind::kInvalid, s.annotation.string(), "", "nothing to save: no annotation was read or given (set_annotation() first)");
  }
  if (Status w = schema::write_annotation(s.annotation, s.annotation_now()); !w) return w;
  s.saved = s.current;
  s.last_save = s.last_tick;  // nullopt before the first tick: autosave then counts from it
  std::error_code ec;
  fs::remove(s.recovery, ec);
  s.recovery_on_disk = false;
  if (ec) return Error(ErrorKind::kIo, s.recovery.string(), "", "saved, but the old recovery file cannot be removed: " + ec.message());
  return Ok{};
}

Status EditSession::tick(double now, bool user_active) {
  State& s = *state_;
  if (!s.last_tick) s.last_tick = now;
  if (!s.last_save) s.last_save = now;
  if (user_active) s.last_active = now;
  if (s.last_active && face_count() > 0) {
    const double until = std::min(now, *s.last_active + s.options.idle_seconds);
    const double counted = std::clamp(until - *s.last_tick, 0.0, std::max(s.options.idle_seconds, 0.0));
    if (counted > 0) {
      const int k = std::clamp(s.last_edited, 0, face_count() - 1);
      s.current.faces[k].edit_seconds += counted;
      s.posed[k].edit_seconds = s.current.faces[k].edit_seconds;
    }
  }
  s.last_tick = now;
  if (!s.dirty()) {
    if (s.recovery_on_disk) {  // undone back to the saved state: the recovery file would bring edits back
      std::error_code ec;
      fs::remove(s.recovery, ec);
      s.recovery_on_disk = false;
      s.recovery_stale = true;
    }
    if (!s.time_unsaved() || now - *s.last_save < s.options.autosave_seconds) return Ok{};
    s.last_save = now;
    return save();
  }
  if (now - *s.last_save >= s.options.autosave_seconds) {
    s.last_save = now;  // also when the save fails: retried after another autosave_seconds
    return save();
  }
  if (s.recovery_stale && (!s.last_recovery || now - *s.last_recovery >= s.options.recovery_seconds)) {
    s.last_recovery = now;
    if (Status w = schema::write_annotation(s.recovery, s.annotation_now()); !w) return w;
    s.recovery_stale = false;
    s.recovery_on_disk = true;
  }
  return Ok{};
}

}  // namespace avateer::annotator
