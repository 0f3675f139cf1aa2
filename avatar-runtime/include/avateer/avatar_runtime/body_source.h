// avateer/avatar_runtime/body_source.h — where 17-joint skeletons come from: a BVH clip, a Kinect
// recording, a replay of one of our recordings, a live OpenNI2/NiTE2 sensor (openni.h), or a
// generated walk (synthetic_walk_source, at the end); open_body_source opens any of them from a
// BodySourceSpec, as the programs' options name them.
//
//   Result<std::unique_ptr<BodySource>> s = open_bvh_source("walk.bvh", {});
//   if (!s) return s.error();
//   while (true) {
//     Result<std::optional<schema::SkeletonFrame>> f = (*s)->next();
//     if (!f) return f.error();        // the source broke (a live sensor); files fail at open
//     if (!*f) break;                  // the end of the clip
//     publish(**f);                    // capture_time_ns: seconds since the source's start, in ns
//   }
//
// Frames: 17 joints in camera space (skeleton.h), in order, with capture_time_ns counted from the
// source's first frame (0) and strictly rising; user empty and sequence = the frame's index in
// this run (the caller sets both before publishing). A file source holds its whole clip in
// memory (the largest shared clip, 1901 frames, is ~2 MB); with `loop` it starts again after the
// last frame, and the times go on rising: pass k adds k * (last time + one mean frame period).
// A live source's times are the sensor's own, rebased to its first frame.
//
// Thread safety: a BodySource is used from one thread. next() on a file source neither
// allocates nor fails.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/bvh_skeleton.h"
#include "avateer/avatar_runtime/kinect.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"

namespace avateer::avatar {

class BodySource {
 public:
  virtual ~BodySource() = default;
  // The next frame; nullopt at the end (never for a looping or live source); an Error when a
  // live source breaks.
  virtual Result<std::optional<schema::SkeletonFrame>> next() = 0;
  // The source's mean frame rate (frames per second; a live sensor's nominal rate).
  virtual double fps() const = 0;
  // One line for the user: what it is and where its joints come from, e.g.
  // "BVH walk.bvh: 195 frames at 30 fps, units cm (guessed: ...)".
  virtual std::string description() const = 0;
  // Whether frames arrive in real time by themselves (a sensor): the caller must not pace them.
  virtual bool live() const { return false; }
  // The map from the source's joints to ours.
  virtual JointMap joint_map() const = 0;
};

// A source over frames held in memory (every file source is one). Frames must have times
// rising strictly from their first (they are rebased so that the first is 0). Fails (kInvalid,
// field "frames[i].capture_time_ns") otherwise, and on an empty list.
struct ClipSourceOptions {
  bool loop = false;
  std::string description;
  JointMap joint_map;
};
Result<std::unique_ptr<BodySource>> clip_source(std::vector<schema::SkeletonFrame> frames, const ClipSourceOptions& options);

struct SourceOptions {
  bool loop = false;
};

// A BVH clip (bvh_skeleton.h: names matched or a joint map, units given or guessed).
Result<std::unique_ptr<BodySource>> open_bvh_source(const std::filesystem::path& path, const BvhSkeletonOptions& bvh,
                                                    const SourceOptions& options = {});
// A Kinect v1 recording (kinect.h).
Result<std::unique_ptr<BodySource>> open_kinect_source(const std::filesystem::path& path, KinectFormat format, const KinectReadOptions& kinect,
                                                       const SourceOptions& options = {});

// A replay of an avateer recording (data_schema/recording.h: avateer-net record, avateer-body
// --record): its body frames (messages on avateer.<room>.<user>.body), decoded and validated, in
// file order. Times: each frame's own capture_time_ns minus the first's; where those do not
// rise strictly (frames from several runs), the recording's arrival offsets are used instead.
// Frames of other streams are ignored; a body message that does not decode fails, naming the
// file and the record (field "records[7]"). With several users' bodies in the file, `user` picks
// one (empty: fails, listing them). No body frame at all fails (kInvalid).
struct ReplaySourceOptions {
  std::string user;  // empty: the only user in the recording
  bool loop = false;
};
Result<std::unique_ptr<BodySource>> open_replay_source(const std::filesystem::path& path, const ReplaySourceOptions& options = {});

}  // namespace avateer::avatar

namespace avateer::avatar {

// A generated walk (src/body_synthetic.cpp), for machines without any sensor, recording or clip:
// a person walking in place (as on a treadmill) `distance` metres in front of the sensor and
// facing it (toward -Z, the left side at -X, skeleton.h), the legs stepping in turn (hip flexion
// between -10 and +25 degrees, the knee bending up to 60 degrees in the swing), the arms swinging
// against the legs with the elbows bent 12-30 degrees, the pelvis and the shoulders
// counter-rotating a few degrees about +Y, the pelvis swaying over the stance leg, and the body
// rising and falling so that the lower ankle stays kSyntheticAnkleHeight * height above the floor
// (y = -sensor_height). Each frame is built by forward kinematics from fixed segment lengths
// (fractions of `height` after Winter's anthropometric table, rounded: thigh and shank 0.245,
// upper arm 0.186, forearm 0.146), so every bone of the 17-joint tree (schema::joint_parent)
// keeps its length in every frame, to float rounding. No orientations; confidence 1; the collars
// synthesised (synthesise_collars). Frame i is at capture_time_ns = round(i * 1e9 / fps) and is a
// pure function of i and the options: two sources with the same options give the same frames.
// One pass is round(seconds * fps) frames (at least one); with `loop` the walk goes on without
// end (it is periodic, so nothing jumps), times rising. Fails (kInvalid, source "synthetic walk",
// the field named, e.g. "fps" "expected 1.0..240.0, found 0.000") on options out of range. next()
// neither allocates nor fails.
inline constexpr double kSyntheticAnkleHeight = 0.039;  // the ankle joint above the floor, / height
struct SyntheticWalkOptions {
  double seconds = 10;         // length of the walk (without loop); > 0
  bool loop = false;           // endless
  double fps = 30;             // 1..240
  double height = 1.75;        // the person's height, metres: 1..2.5; every segment scales with it
  double cycle_seconds = 1.1;  // one gait cycle (two steps): 0.4..4
  double distance = 2.5;       // the hip centre's z, metres: 0.5..10
  double sensor_height = 0.9;  // the sensor above the floor, metres (the floor is y = -sensor_height): 0..3
};
Result<std::unique_ptr<BodySource>> synthetic_walk_source(const SyntheticWalkOptions& options);

}  // namespace avateer::avatar

namespace avateer::avatar {

// One body source as a user names it: the kind, its file, and the options of that kind. An option
// of another kind is refused (kInvalid, naming it), not ignored.
struct BodySourceSpec {
  enum class Kind { kBvh, kKinect, kReplay, kOpenNi, kSynthetic };
  Kind kind = Kind::kSynthetic;
  std::filesystem::path path;  // kBvh, kKinect, kReplay: the file
  bool loop = false;           // file sources and kSynthetic: start again at the end
  // kBvh
  std::string units;                // m, cm, mm, inch or cmu (parse_units); empty: guessed
  std::filesystem::path joint_map;  // a JSON joint map (read_joint_map); empty: names matched
  double turn_degrees = 0;          // about +Y
  // kKinect
  std::string kinect_format;  // msrc12, utkinect or msr3d (parse_kinect_format); required
  double fps = 0;             // utkinect / msr3d frame rate; 0: the format's default
  // kReplay
  std::string user;  // whose body, when the recording holds several
};
// "bvh", "kinect", "replay", "openni", "synthetic".
const char* to_string(BodySourceSpec::Kind kind);

// The source `spec` names, through the factories above (and their failures: each names its file).
// Fails (kInvalid, source "body source spec") on an option set for another kind, a missing file
// or Kinect format, or a value parse_units / parse_kinect_format refuses.
Result<std::unique_ptr<BodySource>> open_body_source(const BodySourceSpec& spec);

}  // namespace avateer::avatar
