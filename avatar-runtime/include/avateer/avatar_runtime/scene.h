// avateer/avatar_runtime/scene.h — the renderer's scene: every user's skinned avatar, posed from
// their latest SkeletonFrame (Algorithm 1, retarget.h) and wearing their live face
// (face_attachment.h), side by side, drawn through render/.
//
//   AvatarLibrary library;                                   // one loaded avatar per file
//   AvatarScene scene;
//   scene.add_user("alice", library.load("avatars/CesiumMan.glb").value());
//   scene.set_skeleton("alice", skeleton_frame);             // latest wins
//   scene.set_face("alice", face_frame);                     // optional: the live face
//   scene.update(seconds);                                   // Algorithm 1 + pose_avatar per user
//   scene.draw(device, scene.default_camera(aspect));        // GPU skinning
//
// Users. A user is a name (net's user names: 1-64 of [A-Za-z0-9_-]; any non-empty name is
// accepted here) with an avatar instance: a shared, immutable Avatar asset (many users may share
// one; AvatarLibrary loads each file once) plus the user's own Retargeter (per-user filter and
// hold state), latest SkeletonFrame / FaceFrame / TextureFrame, pose, face and stream counters.
// Adding and removing users is cheap; GPU meshes are made per asset, so 50 users of one avatar
// upload its parts once.
//
// update(seconds): for each user with a new SkeletonFrame, Algorithm 1 (Retargeter::retarget,
// `seconds` drives its filters) gives a RetargetedPose; then pose_avatar() poses the avatar with
// it and, when the user's latest FaceFrame has a head pose, with that head rotation
// (FaceFrame::head_pose.rotation, template space = avatar space: both +Y up, facing +Z; the
// identity is a face looking at its camera, which becomes the avatar looking at the viewer). A
// user with no SkeletonFrame yet stands in its bind pose. Expression weights of the latest
// FaceFrame become the avatar's morph target weights (see "Expressions"). Each pose is computed
// once per update and reused by every draw.
//
// Layout. Users stand side by side along +X in name order, each avatar's bind bounds centred on
// its slot in x and z, neighbours' bounds `SceneOptions::user_gap` metres apart; the row is
// centred on x = 0. A user's placement is a translation (SceneUser::offset); the avatar's root
// motion (Algorithm 1's root_translation) moves it from there.
//
// Camera. default_camera(aspect) frames all users: bounds(), the union of each user's bind bounds
// moved by its placement and current root translation (so a walking avatar stays in frame), seen
// from the front (+Z, the side avatars face) at the box centre's height, with a vertical field of
// view of SceneOptions::fovy_degrees (30), at the distance where the box's front face fits both
// the height and the width, times SceneOptions::framing_margin (1.1). frame_box() does it for any
// box (avateer-view offline frames the whole clip's bounds with it, so a walk crosses the picture).
//
// Drawing (draw), into the Device's current viewport: a clear to SceneOptions::background (unless
// SceneOptions::clear is false), then per user per avatar part, every part skinned (a rigid part
// by its one matrix, world[node]: part_joint_matrices() in avatar.h), in its glTF base colour:
//   GPU skinning (default): the part's bind mesh (positions, normals, joints, weights) is uploaded
//     once per asset and drawn with render's kSkinnedLambert, DrawParams::bones = the user's
//     matrices for the part (at most render::kMaxBones; a skin with more is skinned on the CPU
//     instead), model = the user's placement;
//   CPU skinning (SceneOptions::gpu_skinning = false: the null backend in tests, a driver without
//     the skinned programs): skin_positions() / skin_normals() (skinning.h) on the CPU, uploaded
//     into a per-user mesh with update_positions / update_normals when the pose or the morph
//     weights changed, drawn with kLambert.
// Then each user's face (FaceAttachment::draw) at its chin anchor, with the attachment's head
// clearance (face_attachment.h).
//
// Expressions (CPU morph, then GPU skin). Each part's morph weights start as the file's own
// (SkinnedPart::default_weights). With a FaceFrame they become avatar.h's expression_weights() of
// the frame's named weights (the bone map's expressions: target = clamp(gain * weight, 0, 1)), or,
// when the bone map has no expressions, default weights with each target whose name equals a
// FaceFrame weight's (ASCII case-insensitive) set to that weight clamped to [0, 1]. A part whose
// weights are not all zero gets a per-user copy of its mesh whose positions (and normals, when
// the targets have normal deltas) are the morphed bind ones (skinning.h's morph step), updated in
// place when the weights change; the GPU skins that copy. With all weights zero the user draws
// the shared bind mesh again.
//
// Ownership: the scene owns the GPU resources it makes on the Device it draws with; they live until
// release(device) or the Device's destruction. Draw with one Device (drawing with another makes
// everything again there and forgets the first's handles).
// Thread safety: one thread's (the render loop); feed it from network threads through a mailbox
// (net's LatestWins). Failures: add_user fails (kInvalid) on an empty or duplicate name, a null
// avatar, or an avatar Algorithm 1 cannot prepare (prepare_retarget's error); set_* fail
// (kInvalid, field "user") for an unknown user, and set_face / set_texture with the attachment's
// errors; draw returns the first render error (drawing what it can). Nothing is printed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/avatar_runtime/face_attachment.h"
#include "avateer/avatar_runtime/hud.h"
#include "avateer/avatar_runtime/retarget.h"
#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/render/device.h"

namespace avateer::avatar {

// The default camera: a 30 degree vertical field of view, 10% margin around the framed box.
inline constexpr float kDefaultFovyDegrees = 30.0f;
inline constexpr float kDefaultFramingMargin = 1.1f;
// Metres between neighbouring avatars' bind bounds.
inline constexpr float kDefaultUserGap = 0.3f;

struct SceneOptions {
  bool gpu_skinning = true;                               // false: CPU skinning (skinning.h) and kLambert
  RetargetOptions retarget;                               // every user's Retargeter
  FaceAttachmentOptions face;                             // every user's face
  float user_gap = kDefaultUserGap;                       // metres, >= 0
  float fovy_degrees = kDefaultFovyDegrees;               // default_camera, in (0, 180)
  float framing_margin = kDefaultFramingMargin;           // >= 1
  Eigen::Vector4f background{0.16f, 0.18f, 0.22f, 1.0f};  // RGBA clear colour
  bool draw_faces = true;
  bool clear = true;             // draw() clears colour and depth first
  bool cull_back_faces = false;  // glTF avatars are often double-sided: off
};

struct SceneCamera {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();        // camera.h look_at
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();  // camera.h perspective
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
};

// The camera that frames `box` (world space, metres) from +Z as default_camera() does. An empty box
// frames a 2 m human-sized box at the origin. Requires aspect > 0, 0 < fovy_degrees < 180.
SceneCamera frame_box(const Eigen::AlignedBox3f& box, float aspect, float fovy_degrees = kDefaultFovyDegrees, float margin = kDefaultFramingMargin);

// What one draw did, for tests and the HUD.
struct SceneDrawStats {
  std::size_t users = 0;
  std::size_t part_draws = 0;      // avatar parts drawn
  std::size_t gpu_skinned = 0;     // ... of which with bones (kSkinnedLambert)
  std::size_t cpu_skinned = 0;     // ... skinned on the CPU
  std::size_t rigid = 0;           // ... rigid parts
  std::size_t morphed = 0;         // ... drawn from a per-user morphed copy
  std::size_t faces = 0;           // faces drawn
  std::size_t max_bones = 0;       // the most bones one draw carried
  std::size_t meshes_created = 0;  // meshes made by this draw (0 once everything is uploaded)
};

// A read-only view of one user, for tests, the HUD and programs.
struct SceneUser {
  std::string name;
  std::shared_ptr<const Avatar> avatar;
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();  // the placement (metres)
  std::optional<schema::SkeletonFrame> skeleton;     // latest given
  std::optional<schema::FaceFrame> face;             // latest given
  std::optional<RetargetedPose> retargeted;          // after update(), once a skeleton came
  AvatarPose pose;                                   // after update() (bind pose before)
  std::vector<std::vector<float>> morph_weights;     // per Avatar::parts entry: its K target weights
  const FaceAttachment* face_attachment = nullptr;   // when the user has a face template
  UserStats stats;                                   // set_stats(), or the scene's own counters
};

// Loads each avatar file once and hands out shared, immutable instances.
class AvatarLibrary {
 public:
  // The avatar at `path` with `options` (bone map), loaded on first use (load_avatar's errors).
  Result<std::shared_ptr<const Avatar>> load(const std::filesystem::path& path, const AvatarOptions& options = {});
  // The generated capsule man (capsule_man_avatar), made once.
  std::shared_ptr<const Avatar> capsule_man();
  std::size_t size() const { return avatars_.size(); }

 private:
  std::map<std::string, std::shared_ptr<const Avatar>> avatars_;
};

// A simple skinned avatar made in code, so the renderer works without any avatar file: a "capsule
// man" 1.75 m tall facing +Z in a T-pose, one node per each of the 17 joints (named as Unity/VRM
// humanoid bones: Hips, Neck, Head, LeftShoulder, LeftUpperArm, LeftLowerArm, LeftHand, ...,
// LeftUpperLeg, LeftLowerLeg, LeftFoot), a capsule per bone skinned rigidly to the bone's joint
// and blended over the last few centimetres into the next, a sphere for the head, one skin, no
// morph targets. Deterministic. Its source is "capsule-man".
Avatar capsule_man_avatar();

class AvatarScene {
 public:
  explicit AvatarScene(SceneOptions options = {});
  ~AvatarScene();
  AvatarScene(AvatarScene&&) noexcept;
  AvatarScene& operator=(AvatarScene&&) noexcept;
  AvatarScene(const AvatarScene&) = delete;
  AvatarScene& operator=(const AvatarScene&) = delete;

  const SceneOptions& options() const;

  // --- Users
  Status add_user(const std::string& name, std::shared_ptr<const Avatar> avatar);
  bool remove_user(const std::string& name);  // false when there is no such user
  bool has_user(const std::string& name) const;
  std::size_t user_count() const;
  std::vector<std::string> user_names() const;  // in layout order (by name)
  std::optional<SceneUser> user(const std::string& name) const;

  // The user's face template (Algorithm 2's); without one the user's FaceFrames only drive the
  // head and the expressions. Fails as FaceAttachment::create does.
  Status set_face_template(const std::string& name, std::shared_ptr<const face::FaceTemplate> t);

  // --- Frames (latest wins; `receive_seconds`: when it arrived, for the rate; latency_ms when known)
  Status set_skeleton(const std::string& name, const schema::SkeletonFrame& frame, double receive_seconds = 0,
                      std::optional<double> latency_ms = std::nullopt);
  Status set_face(const std::string& name, const schema::FaceFrame& frame, double receive_seconds = 0,
                  std::optional<double> latency_ms = std::nullopt);
  Status set_texture(const std::string& name, const schema::TextureFrame& frame);
  // Replaces the scene's own counters for this user (e.g. with net's channel statistics).
  Status set_stats(const std::string& name, const UserStats& stats);

  // --- Per frame
  void update(double seconds);
  Eigen::AlignedBox3f bounds() const;  // the box default_camera frames
  SceneCamera default_camera(float aspect) const;
  Status draw(render::Device& device, const SceneCamera& camera);
  const SceneDrawStats& last_draw() const;
  // The HUD's entries (user, avatar file name, stats at `now_seconds`), in layout order.
  std::vector<HudEntry> hud_entries(double now_seconds) const;

  // --- GPU resources
  void release(render::Device& device);  // destroys what this scene made on `device`

  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace avateer::avatar
