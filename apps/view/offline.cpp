// avateer-view offline: a BVH or Kinect clip retargeted onto an avatar (Algorithm 1) and rendered
// to numbered PNG frames without the network; optionally a face recording (FaceFrames and
// TextureFrames of an avateer recording) drives the avatar's face at the same times.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/avatar_runtime/skeleton.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "common/template_arg.h"
#include "view/view.h"

namespace fs = std::filesystem;

namespace avateer::apps::view {
namespace {

// A clip's frames turned about +Y by `degrees` (Kinect sources have no turn option of their own).
schema::SkeletonFrame turned(const schema::SkeletonFrame& f, double degrees) {
  if (degrees == 0) return f;
  const Eigen::Matrix3f r = Eigen::AngleAxisf(static_cast<float>(degrees * M_PI / 180.0), Eigen::Vector3f::UnitY()).toRotationMatrix();
  schema::SkeletonFrame out = f;
  for (auto& j : out.joints) {
    j.position = r * j.position;
    if (j.orientation) j.orientation = r * *j.orientation;
  }
  return out;
}

// The face messages of a recording, by time.
struct FaceTrack {
  struct Item {
    double seconds = 0;
    std::optional<schema::FaceFrame> face;
    std::optional<schema::TextureFrame> texture;
  };
  std::vector<Item> items;
  std::string template_id;
  std::size_t next = 0;
};

Result<FaceTrack> read_face_track(const fs::path& path) {
  auto rec = schema::read_recording(path, {.allow_truncated_tail = true});
  if (!rec) return rec.error();
  FaceTrack track;
  std::string user;
  for (std::size_t i = 0; i < rec->messages.size(); ++i) {
    const schema::RecordedMessage& m = rec->messages[i];
    const std::string source = path.string() + ": records[" + std::to_string(i) + "] (" + m.subject + ")";
    const double t = static_cast<double>(m.time_offset_ns) * 1e-9;
    switch (schema::identify_message(m.payload)) {
      case schema::MessageKind::kFaceFrame: {
        auto f = schema::decode_face_frame(m.payload, source);
        if (!f) return f.error();
        if (user.empty()) user = f->user;
        if (f->user != user) continue;  // the first face user's only
        if (track.template_id.empty()) track.template_id = f->template_id;
        track.items.push_back({t, std::move(f).value(), std::nullopt});
        break;
      }
      case schema::MessageKind::kTextureFrame: {
        auto tf = schema::decode_texture_frame(m.payload, source);
        if (!tf) return tf.error();
        if (!user.empty() && tf->user != user) continue;
        track.items.push_back({t, std::nullopt, std::move(tf).value()});
        break;
      }
      default: break;  // bodies, announces: not this track's
    }
  }
  if (track.items.empty()) return Error(ErrorKind::kInvalid, path.string(), "messages", "the recording holds no FaceFrame or TextureFrame");
  // Content time, not arrival time: a face at its capture time, a texture at the capture time of
  // the face it was taken from (face_sequence). A recording made offline holds processing-time
  // offsets, which would put the first textures behind the faces they belong to. Messages without
  // such a time (a texture whose face is not in the recording) keep their arrival offsets, moved
  // onto the capture clock of the first face.
  std::map<std::uint64_t, double> face_time;
  std::optional<double> clock_shift;  // capture seconds - arrival seconds, of the first face
  for (auto& item : track.items) {
    if (!item.face) continue;
    const double capture = static_cast<double>(item.face->capture_time_ns) * 1e-9;
    if (!clock_shift) clock_shift = capture - item.seconds;
    face_time[item.face->sequence] = capture;
    item.seconds = capture;
  }
  for (auto& item : track.items) {
    if (!item.texture) continue;
    auto found = face_time.find(item.texture->face_sequence);
    item.seconds = found != face_time.end() ? found->second : item.seconds + clock_shift.value_or(0.0);
  }
  std::stable_sort(track.items.begin(), track.items.end(), [](const FaceTrack::Item& a, const FaceTrack::Item& b) { return a.seconds < b.seconds; });
  // Times from the first face message.
  const double first = track.items.front().seconds;
  for (auto& item : track.items) item.seconds -= first;
  return track;
}

}  // namespace

int run_offline(const ViewOptions& o) {
  // The clip.
  const bool bvh = !o.bvh.empty();
  const double turn = o.turn_degrees.value_or(bvh ? 180.0 : 0.0);
  avatar::BodySourceSpec spec;
  if (bvh) {
    spec.kind = avatar::BodySourceSpec::Kind::kBvh;
    spec.path = o.bvh;
    spec.turn_degrees = turn;
    spec.units = o.units;
  } else {
    spec.kind = avatar::BodySourceSpec::Kind::kKinect;
    spec.path = o.kinect;
    spec.kinect_format = o.kinect_format;
  }
  auto source = avatar::open_body_source(spec);
  if (!source) return fail(source.error());
  avatar::BodySource& clip = **source;

  // The avatar and the scene.
  avatar::AvatarLibrary library;
  auto avatar_asset = load_view_avatar(library, o);
  if (!avatar_asset) return fail(avatar_asset.error());
  avatar::SceneOptions so;
  so.gpu_skinning = !o.cpu_skinning;
  avatar::AvatarScene scene(so);
  if (Status s = scene.add_user(o.user, *avatar_asset); !s) return fail(s.error());

  std::optional<FaceTrack> faces;
  if (!o.face_recording.empty()) {
    auto track = read_face_track(o.face_recording);
    if (!track) return fail(track.error());
    faces.emplace(std::move(track).value());
    std::string which = o.template_arg;
    if (which.empty()) which = "default";
    auto tmpl = load_template_arg(which);
    if (!tmpl) return fail(tmpl.error());
    if (Status s = scene.set_face_template(o.user, std::make_shared<const face::FaceTemplate>(std::move(tmpl).value())); !s) return fail(s.error());
  }

  // Every frame first (the clip is in memory anyway): the fixed camera frames the whole walk.
  std::vector<schema::SkeletonFrame> frames;
  for (;;) {
    if (o.frames > 0 && static_cast<long long>(frames.size()) >= o.frames) break;
    auto next = clip.next();
    if (!next) return fail(next.error());
    if (!*next) break;
    schema::SkeletonFrame f = bvh ? **next : turned(**next, turn);
    if (o.mirror) f = avatar::mirror_skeleton(f);
    f.user = o.user;
    frames.push_back(std::move(f));
  }
  if (frames.empty()) return fail(Error(ErrorKind::kInvalid, (bvh ? o.bvh : o.kinect).string(), "frames", "the clip has no frames"));

  Eigen::AlignedBox3f walk;
  walk.setEmpty();
  {
    avatar::AvatarScene probe(so);
    (void)probe.add_user(o.user, *avatar_asset);
    for (const auto& f : frames) {
      const double t = static_cast<double>(f.capture_time_ns) * 1e-9;
      (void)probe.set_skeleton(o.user, f, t);
      probe.update(t);
      walk.extend(probe.bounds());
    }
  }

  auto output = FrameOutput::open(o);
  if (!output) return fail(output.error());
  render::Device& device = output->device();
  output->set_planned_frames(static_cast<long long>(frames.size()));
  avatar::Hud hud;
  if (!o.quiet) {
    std::cerr << "avateer-view: " << clip.description() << "\n"
              << "avateer-view: avatar " << (*avatar_asset)->source << " on " << device.description() << "\n";
    for (const std::string& j : (*avatar_asset)->unmapped) std::cerr << "avateer-view: the avatar has no node for joint " << j << "\n";
  }

  const auto start = std::chrono::steady_clock::now();
  long long drawn = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (stop_requested().load() || output->window_closed()) break;
    const double t = static_cast<double>(frames[i].capture_time_ns) * 1e-9;
    if (Status s = scene.set_skeleton(o.user, frames[i], t); !s) return fail(s.error());
    if (faces) {
      while (faces->next < faces->items.size() && faces->items[faces->next].seconds <= t) {
        const auto& item = faces->items[faces->next++];
        Status s = item.face ? scene.set_face(o.user, *item.face, t) : scene.set_texture(o.user, *item.texture);
        if (!s && !o.quiet) std::cerr << "avateer-view: " << s.error().message() << "\n";
      }
    }
    scene.update(t);
    const std::vector<std::string> lines = o.hud ? avatar::hud_lines(scene.hud_entries(t)) : std::vector<std::string>{};
    const int hud_height = lines.empty() ? 0 : avatar::hud_image_size(lines, o.width).height;
    const avatar::SceneCamera camera = framed_camera(walk, output->aspect(), hud_height, device.framebuffer_size().height, scene.options());
    if (Status s = scene.draw(device, camera); !s) return fail(s.error());
    if (Status s = hud.draw(device, lines); !s) return fail(s.error());
    if (Status s = output->finish_frame(static_cast<long long>(i)); !s) return fail(s.error());
    ++drawn;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto written = output->close();
  if (!written) return fail(written.error());
  std::printf("frames %lld  written %lld  fps %.1f\n", drawn, *written, seconds > 0 ? drawn / seconds : 0.0);
  return 0;
}

}  // namespace avateer::apps::view
