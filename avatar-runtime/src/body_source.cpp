// Body sources over files (body_source.h): clips in memory, BVH, Kinect, replays of recordings.
#include "avateer/avatar_runtime/body_source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "avateer/data_schema/recording.h"

namespace avateer::avatar {
namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

class ClipSource final : public BodySource {
 public:
  ClipSource(std::vector<schema::SkeletonFrame> frames, ClipSourceOptions options) : frames_(std::move(frames)), options_(std::move(options)) {
    const std::int64_t last = frames_.back().capture_time_ns;
    fps_ = frames_.size() > 1 ? static_cast<double>(frames_.size() - 1) / (static_cast<double>(last) * 1e-9) : 0.0;
    // One pass lasts the last frame's time plus one mean period (a one-frame clip: 1/30 s).
    const double period_ns = frames_.size() > 1 ? static_cast<double>(last) / static_cast<double>(frames_.size() - 1) : 1e9 / 30.0;
    pass_ns_ = last + static_cast<std::int64_t>(std::llround(period_ns));
  }

  Result<std::optional<schema::SkeletonFrame>> next() override {
    if (index_ == frames_.size()) {
      if (!options_.loop) return std::optional<schema::SkeletonFrame>();
      index_ = 0;
      ++pass_;
    }
    schema::SkeletonFrame f = frames_[index_++];
    f.capture_time_ns += pass_ * pass_ns_;
    f.sequence = emitted_++;
    return std::optional<schema::SkeletonFrame>(std::move(f));
  }
  double fps() const override { return fps_; }
  std::string description() const override { return options_.description; }
  JointMap joint_map() const override { return options_.joint_map; }

 private:
  std::vector<schema::SkeletonFrame> frames_;
  ClipSourceOptions options_;
  double fps_ = 0;
  std::int64_t pass_ns_ = 0;
  std::int64_t pass_ = 0;
  std::size_t index_ = 0;
  std::uint64_t emitted_ = 0;
};

// "avateer.<room>.<user>.body" -> user; nullopt for any other subject.
std::optional<std::string> body_user(const std::string& subject) {
  std::vector<std::string> tokens;
  std::size_t start = 0;
  while (true) {
    const auto dot = subject.find('.', start);
    tokens.push_back(subject.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (tokens.size() != 4 || tokens[0] != "avateer" || tokens[3] != "body") return std::nullopt;
  return tokens[2];
}

}  // namespace

Result<std::unique_ptr<BodySource>> clip_source(std::vector<schema::SkeletonFrame> frames, const ClipSourceOptions& options) {
  if (frames.empty()) return Error(ErrorKind::kInvalid, options.description, "frames", "no frames");
  const std::int64_t t0 = frames.front().capture_time_ns;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i > 0 && frames[i].capture_time_ns <= frames[i - 1].capture_time_ns) {
      return Error(
          ErrorKind::kInvalid, options.description, "frames[" + std::to_string(i) + "].capture_time_ns",
          "times must rise strictly: " + std::to_string(frames[i].capture_time_ns) + " after " + std::to_string(frames[i - 1].capture_time_ns));
    }
  }
  for (schema::SkeletonFrame& f : frames) f.capture_time_ns -= t0;
  return std::unique_ptr<BodySource>(std::make_unique<ClipSource>(std::move(frames), options));
}

Result<std::unique_ptr<BodySource>> open_bvh_source(const std::filesystem::path& path, const BvhSkeletonOptions& bvh, const SourceOptions& options) {
  auto clip = read_bvh_skeleton(path, bvh);
  if (!clip) return clip.error();
  if (clip->frames.empty()) return Error(ErrorKind::kInvalid, path.string(), "Frames", "the clip has no frames");
  ClipSourceOptions co;
  co.loop = options.loop;
  co.joint_map = clip->joint_map;
  co.description = "BVH " + path.string() + ": " + std::to_string(clip->frames.size()) + " frames at " + fixed(clip->fps, 1) +
                   " fps; units: " + clip->units.reason;
  return clip_source(std::move(clip->frames), co);
}

Result<std::unique_ptr<BodySource>> open_kinect_source(const std::filesystem::path& path, KinectFormat format, const KinectReadOptions& kinect,
                                                       const SourceOptions& options) {
  auto clip = read_kinect(path, format, kinect);
  if (!clip) return clip.error();
  ClipSourceOptions co;
  co.loop = options.loop;
  co.joint_map = clip->joint_map;
  co.description = std::string("Kinect ") + to_string(format) + " " + path.string() + ": " + std::to_string(clip->frames.size()) + " frames, " +
                   fixed(clip->fps, 1) + " fps mean";
  if (clip->time_base_fps > 0) co.description += " (times at " + fixed(clip->time_base_fps, 1) + " fps)";
  if (clip->untracked_skipped) co.description += ", " + std::to_string(clip->untracked_skipped) + " untracked rows skipped";
  if (clip->duplicates_dropped) co.description += ", " + std::to_string(clip->duplicates_dropped) + " repeated frames dropped";
  return clip_source(std::move(clip->frames), co);
}

Result<std::unique_ptr<BodySource>> open_replay_source(const std::filesystem::path& path, const ReplaySourceOptions& options) {
  auto rec = schema::read_recording(path);
  if (!rec) return rec.error();
  const std::string source = path.string();
  std::set<std::string> users;
  for (const schema::RecordedMessage& m : rec->messages) {
    if (auto u = body_user(m.subject)) users.insert(*u);
  }
  if (users.empty())
    return Error(ErrorKind::kInvalid, source, "messages", "the recording holds no body frames (no subject avateer.<room>.<user>.body)");
  std::string user = options.user;
  if (user.empty()) {
    if (users.size() > 1) {
      std::string list;
      for (const std::string& u : users) list += (list.empty() ? "" : ", ") + u;
      return Error(ErrorKind::kInvalid, source, "user", "the recording holds the bodies of several users (" + list + "): pick one");
    }
    user = *users.begin();
  } else if (!users.count(user)) {
    return Error(ErrorKind::kInvalid, source, "user", "the recording holds no body frames of user \"" + user + "\"");
  }
  std::vector<schema::SkeletonFrame> frames;
  std::vector<std::int64_t> arrivals;
  for (std::size_t i = 0; i < rec->messages.size(); ++i) {
    const schema::RecordedMessage& m = rec->messages[i];
    const auto u = body_user(m.subject);
    if (!u || *u != user) continue;
    auto f = schema::decode_skeleton_frame(m.payload, m.subject);
    if (!f) return Error(f.error().kind(), source, "records[" + std::to_string(i) + "]", f.error().message());
    frames.push_back(std::move(f).value());
    arrivals.push_back(m.time_offset_ns);
  }
  bool rising = true;
  for (std::size_t i = 1; i < frames.size(); ++i) rising = rising && frames[i].capture_time_ns > frames[i - 1].capture_time_ns;
  std::string times = "capture times";
  if (!rising) {
    // Arrival offsets are non-decreasing; ties (two frames in one tick) are spread by 1 ns.
    times = "arrival times";
    for (std::size_t i = 0; i < frames.size(); ++i) {
      frames[i].capture_time_ns = i > 0 ? std::max(arrivals[i], frames[i - 1].capture_time_ns + 1) : arrivals[i];
    }
  }
  ClipSourceOptions co;
  co.loop = options.loop;
  JointMap identity;
  for (int i = 0; i < schema::kSkeletonJointCount; ++i)
    identity.joints[i] = JointMap::Entry{schema::joint_name(static_cast<schema::SkeletonJoint>(i)), i};
  co.joint_map = identity;
  co.description = "replay " + source + ": " + std::to_string(frames.size()) + " body frames of " + user + " (" + times + ")";
  return clip_source(std::move(frames), co);
}

}  // namespace avateer::avatar
