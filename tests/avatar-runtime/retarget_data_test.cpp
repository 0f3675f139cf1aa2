// Algorithm 1 (retarget.h) on every shared real clip (../shared/data/body: the BVH clips of
// bvh/cmu_131 and bvh/bandai_namco through bvh_skeleton.h, the Kinect v1 recordings of
// kinect/msrc12, kinect/utkinect and kinect/msr_action3d through kinect.h), retargeted onto
// (a) the synthetic T-pose rig and (b) every shared avatar's rig (avatars/*.glb with the repo's
// bone-maps/<name>.json, retarget_rig(load_avatar(...))). Cones and filter off; every frame:
//   - nothing is NaN;
//   - a bone holds exactly when its input is bad (a joint below min_confidence, not finite, or a
//     tracked bone shorter than kMinTrackedBone);
//   - the re-chained bone lengths are the avatar's, to 1e-5 relative (root motion off, so that the
//     positions stay near the avatar and float rounding of far positions does not enter); with
//     root motion on, the same positions moved by root_translation;
//   - each bone's retargeted direction global[i] * d_i is the tracked direction s_i to within
//     1 degree (BVH clips: also with the twist option, which must not move it);
//   - on the avatars, every 5th frame through pose_avatar: the posed avatar's joint nodes (for a
//     tip bone: its bind tip, carried by its node's motion) are apart by L_i along s_i (1e-4
//     relative, 1 degree).
// Prints per clip the frames, the held bones and the largest direction error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/avatar_runtime/bvh_skeleton.h"
#include "avateer/avatar_runtime/kinect.h"
#include "avateer/avatar_runtime/retarget.h"
#include "retarget_fixtures.h"
#include "retarget_legacy.h"
#include "testing.h"

namespace avateer::avatar {
namespace {

using namespace retarget_fixtures;
using Eigen::Vector3f;

struct Clip {
  std::string name;
  std::vector<schema::SkeletonFrame> frames;
  double fps = 30;
  bool has_orientations = false;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<std::filesystem::path> files_in(const std::filesystem::path& folder, const std::string& prefix, const std::string& suffix) {
  std::vector<std::filesystem::path> out;
  if (!std::filesystem::is_directory(folder)) return out;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && ends_with(name, suffix)) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every shared clip, read once.
const std::vector<Clip>& clips() {
  static const std::vector<Clip> all = [] {
    std::vector<Clip> v;
    const std::filesystem::path body = testing::shared_data("body");
    if (body.empty()) return v;
    for (const char* folder : {"bvh/cmu_131", "bvh/bandai_namco"}) {
      for (const auto& path : files_in(body / folder, "", ".bvh")) {
        Result<BvhClip> c = read_bvh_skeleton(path);
        EXPECT_TRUE(c.ok()) << c.error().message();
        if (!c.ok()) continue;
        v.push_back({std::string(folder) + "/" + path.filename().string(), c->frames, c->fps, true});
      }
    }
    struct KinectFolder {
      const char* folder;
      const char* prefix;
      const char* suffix;
      KinectFormat format;
    };
    for (const KinectFolder& k : {KinectFolder{"kinect/msrc12", "", ".csv", KinectFormat::kMsrc12},
                                  KinectFolder{"kinect/utkinect", "joints_", ".txt", KinectFormat::kUtKinect},
                                  KinectFolder{"kinect/msr_action3d", "", "_skeleton3D.txt", KinectFormat::kMsrAction3d}}) {
      for (const auto& path : files_in(body / k.folder, k.prefix, k.suffix)) {
        Result<KinectClip> c = read_kinect(path, k.format);
        EXPECT_TRUE(c.ok()) << c.error().message();
        if (!c.ok()) continue;
        v.push_back({std::string(k.folder) + "/" + path.filename().string(), c->frames, c->fps > 0 ? c->fps : 30, false});
      }
    }
    return v;
  }();
  return all;
}

struct Rig {
  std::string name;
  RetargetModel model;
  const Avatar* avatar = nullptr;  // for the pose_avatar check; nullptr for the synthetic rig
};

// The shared avatars, loaded once (with the repo's bone map where there is one).
const std::vector<Avatar>& avatars() {
  static const std::vector<Avatar> all = [] {
    std::vector<Avatar> v;
    const std::filesystem::path folder = testing::shared_data("avatars");
    if (folder.empty()) return v;
    for (const char* ext : {".glb", ".gltf", ".vrm"}) {
      for (const auto& path : files_in(folder, "", ext)) {
        AvatarOptions options;
        const std::filesystem::path map = testing::source_root() / "bone-maps" / (path.stem().string() + ".json");
        if (std::filesystem::exists(map)) options.bone_map = map;
        Result<Avatar> a = load_avatar(path, options);
        EXPECT_TRUE(a.ok()) << a.error().message();
        if (a.ok()) v.push_back(std::move(a).value());
      }
    }
    return v;
  }();
  return all;
}

// Whether bone i's input is bad this frame (retarget.h, "Failures"), judged from the frame alone.
bool bad_input(const RetargetModel& m, const RetargetOptions& o, const schema::SkeletonFrame& f, int i) {
  const int c = m.tracked_child[i];
  const auto good = [&](int j) { return f.joints[j].confidence >= o.min_confidence && f.joints[j].position.allFinite(); };
  if (!good(i) || !good(c)) return true;
  return !((f.joints[c].position - f.joints[i].position).norm() > kMinTrackedBone);
}

struct Tally {
  long frames = 0, held = 0;
  double worst_degrees = 0, worst_length = 0, worst_avatar_degrees = 0, worst_avatar_length = 0;
  long avatar_bones = 0;  // posed bones checked
};

// One clip onto one rig with `options` (cones and filter off), every check of the header.
void check_clip(const Clip& clip, const Rig& rig, RetargetOptions options, Tally& t) {
  const RetargetModel& m = rig.model;
  options.root_motion = false;
  RetargetOptions moving = options;
  moving.root_motion = true;
  Retargeter r(m, options), r_moving(m, moving);
  for (std::size_t k = 0; k < clip.frames.size(); ++k) {
    const schema::SkeletonFrame& f = clip.frames[k];
    const double seconds = static_cast<double>(f.capture_time_ns) * 1e-9;
    const RetargetedPose pose = r.retarget(f, seconds);
    ASSERT_TRUE(all_finite(pose)) << "frame " << k;
    ++t.frames;
    for (int i = 0; i < kJointCount; ++i) {
      const char* name = schema::joint_name(static_cast<Joint>(i));
      const int c = m.tracked_child[i];
      if (m.has_direction(i) && c >= 0) {
        const bool bad = bad_input(m, options, f, i);
        ASSERT_EQ(pose.held[i], bad) << "frame " << k << " bone " << name;
        if (bad) {
          ++t.held;
        } else {
          const Vector3f s = flip(f.joints[c].position) - flip(f.joints[i].position);  // camera -> avatar space
          const double error = angle_degrees(pose.global[i] * m.rest_direction[i], s);
          t.worst_degrees = std::max(t.worst_degrees, error);
          ASSERT_LT(error, 1.0) << "frame " << k << " bone " << name;
        }
      }
      if (const int b = m.bone_child[i]; b >= 0) {
        const double length = (pose.positions[b] - pose.positions[i]).norm();
        const double relative = std::abs(length - m.bone_length[i]) / std::max(m.bone_length[i], 1e-6f);
        if (m.bone_length[i] > 0) t.worst_length = std::max(t.worst_length, relative);
        ASSERT_LE(std::abs(length - m.bone_length[i]), 1e-5 * m.bone_length[i] + 1e-7) << "frame " << k << " bone " << name;
      }
    }
    // Root motion only moves everything by root_translation.
    const RetargetedPose moved = r_moving.retarget(f, seconds);
    ASSERT_TRUE(all_finite(moved)) << "frame " << k;
    for (int j = 0; j < kJointCount; ++j) {
      const float scale = 1.0f + moved.positions[j].norm();
      ASSERT_LT((moved.positions[j] - moved.root_translation - pose.positions[j]).norm(), 1e-5f * scale) << "frame " << k;
    }
    // The posed avatar's joint nodes (or, for a tip bone, its bind tip carried by the node's
    // motion) follow the retargeted bones.
    if (rig.avatar && k % 5 == 0) {
      const AvatarPose posed = pose_avatar(*rig.avatar, pose);
      for (int i = 0; i < kJointCount; ++i) {
        const int b = m.bone_child[i];
        if (!m.has_direction(i) || m.tracked_child[i] < 0 || pose.held[i]) continue;
        const auto ni = rig.avatar->joint_nodes[i];
        if (!ni) continue;
        Vector3f end;
        if (b >= 0) {
          const auto nb = rig.avatar->joint_nodes[b];
          if (!nb) continue;
          end = posed.world[*nb].topRightCorner<3, 1>();
        } else {
          end = (posed.motion[*ni] * m.rig.bind_tips[i]->homogeneous()).head<3>();
        }
        ++t.avatar_bones;
        const Vector3f bone = end - posed.world[*ni].topRightCorner<3, 1>();
        const Vector3f s = flip(f.joints[m.tracked_child[i]].position) - flip(f.joints[i].position);
        const double error = angle_degrees(bone, s);
        const double relative = std::abs(bone.norm() - m.bone_length[i]) / m.bone_length[i];
        t.worst_avatar_degrees = std::max(t.worst_avatar_degrees, error);
        t.worst_avatar_length = std::max(t.worst_avatar_length, relative);
        ASSERT_LT(error, 1.0) << "frame " << k << " avatar bone " << schema::joint_name(static_cast<Joint>(i));
        ASSERT_LT(relative, 1e-4) << "frame " << k << " avatar bone " << schema::joint_name(static_cast<Joint>(i));
      }
    }
  }
}

void run_all(const std::vector<Rig>& rigs) {
  ASSERT_GE(clips().size(), 29u) << "expected the 15 BVH and 14 Kinect clips of ../shared/data/body";
  for (const Rig& rig : rigs) {
    for (const Clip& clip : clips()) {
      SCOPED_TRACE(rig.name + " <- " + clip.name);
      Tally plain, twisted;
      check_clip(clip, rig, {}, plain);
      if (clip.has_orientations) check_clip(clip, rig, {.twist = true}, twisted);
      if (::testing::Test::HasFatalFailure()) return;
      std::printf("%-22s <- %-52s %5ld frames, %4ld held bones, worst direction %.1e deg", rig.name.c_str(), clip.name.c_str(), plain.frames,
                  plain.held, plain.worst_degrees);
      if (clip.has_orientations) std::printf(" (twist %.1e)", twisted.worst_degrees);
      std::printf(", length %.1e", plain.worst_length);
      if (rig.avatar) {
        std::printf(", posed avatar (%ld bones) %.1e deg %.1e", plain.avatar_bones, plain.worst_avatar_degrees, plain.worst_avatar_length);
        EXPECT_GT(plain.avatar_bones, 0);
      }
      std::printf("\n");
    }
  }
}

TEST(RetargetData, EveryClipOntoTheSyntheticTPoseRig) {
  AVATEER_REQUIRE_DATA(body, "body");
  Result<RetargetModel> m = prepare_retarget(tpose_rig());
  ASSERT_TRUE(m.ok()) << m.error().message();
  run_all({Rig{"T-pose rig", m.value(), nullptr}});
}

TEST(RetargetData, EveryClipOntoEverySharedAvatar) {
  AVATEER_REQUIRE_DATA(body, "body");
  AVATEER_REQUIRE_DATA(folder, "avatars");
  ASSERT_FALSE(avatars().empty());
  std::vector<Rig> rigs;
  for (const Avatar& a : avatars()) {
    Result<RetargetModel> m = prepare_retarget(retarget_rig(a));
    ASSERT_TRUE(m.ok()) << a.source << ": " << m.error().message();
    rigs.push_back({std::filesystem::path(a.source).filename().string(), m.value(), &a});
  }
  run_all(rigs);
}

// The split retarget() (named steps around the paper's loop) against the function it replaced,
// kept verbatim in retarget_legacy.h: every output, bit for bit, on every clip and rig, with the
// defaults, with every option beyond the paper on, and with everything off.
bool same_bits(const RetargetedPose& a, const RetargetedPose& b, std::string& where) {
  const auto same = [](const auto& x, const auto& y) { return std::memcmp(x.data(), y.data(), sizeof(float) * x.size()) == 0; };
  for (int i = 0; i < kJointCount; ++i) {
    const std::string joint = schema::joint_name(static_cast<Joint>(i));
    if (!same(a.global[i].coeffs(), b.global[i].coeffs()))
      where = "global[" + joint + "]";
    else if (!same(a.local[i].coeffs(), b.local[i].coeffs()))
      where = "local[" + joint + "]";
    else if (!same(a.positions[i], b.positions[i]))
      where = "positions[" + joint + "]";
    else if (a.held[i] != b.held[i])
      where = "held[" + joint + "]";
    if (!where.empty()) return false;
  }
  if (!same(a.root_translation, b.root_translation)) where = "root_translation";
  return where.empty();
}

TEST(RetargetData, TheSplitStepsGiveTheLegacyPosesBitForBit) {
  AVATEER_REQUIRE_DATA(body, "body");
  std::vector<RetargetModel> models = {prepare_retarget(tpose_rig()).value()};
  for (const Avatar& a : avatars()) models.push_back(prepare_retarget(retarget_rig(a)).value());
  const std::vector<RetargetOptions> option_sets = {
      {}, {.root_motion = true, .twist = true, .cones = true, .filter = true}, {.face_viewer = false, .root_motion = false}};
  long frames = 0;
  for (const RetargetModel& m : models) {
    for (const RetargetOptions& o : option_sets) {
      for (const Clip& clip : clips()) {
        Retargeter split(m, o);
        legacy::Retargeter old(m, o);
        for (std::size_t k = 0; k < clip.frames.size(); ++k) {
          const double seconds = static_cast<double>(k) / clip.fps;
          std::string where;
          ASSERT_TRUE(same_bits(split.retarget(clip.frames[k], seconds), old.retarget(clip.frames[k], seconds), where))
              << clip.name << " frame " << k << ": " << where << " differs";
          ++frames;
        }
      }
    }
  }
  std::printf("%ld frames (%zu rigs x %zu option sets x %zu clips) bit-identical\n", frames, models.size(), option_sets.size(), clips().size());
  EXPECT_GT(frames, 0);
}

}  // namespace
}  // namespace avateer::avatar
