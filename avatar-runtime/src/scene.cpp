// AvatarScene (scene.h): users, frames, Algorithm 1 + posing per update, layout and camera.
// Drawing is scene_gpu.cpp; the capsule man is scene_capsule_man.cpp.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <utility>

#include "avateer/render/camera.h"
#include "scene_state.h"

namespace avateer::avatar {
namespace {

constexpr const char* kSource = "AvatarScene";

Error unknown_user(const std::string& name) { return Error(ErrorKind::kInvalid, kSource, "user", "no user \"" + name + "\" in the scene"); }

bool iequal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  }
  return true;
}

Eigen::AlignedBox3f avatar_box(const Avatar& a) {
  if (!a.bind_bounds.isEmpty()) return a.bind_bounds;
  // An avatar without bounds (should not happen): a human-sized box at the origin.
  return Eigen::AlignedBox3f(Eigen::Vector3f(-0.3f, 0.0f, -0.15f), Eigen::Vector3f(0.3f, 1.8f, 0.15f));
}

}  // namespace

std::vector<float> scene_morph_weights(const Avatar& avatar, const SkinnedPart& part, const schema::FaceFrame& frame) {
  if (!avatar.expressions.empty()) return expression_weights(avatar, part, frame.weights);
  // No expressions in the bone map: a FaceFrame weight named as a target drives it, gain 1.
  std::vector<float> w = part.default_weights;
  w.resize(part.target_names.size(), 0.0f);
  for (std::size_t k = 0; k < part.target_names.size(); ++k) {
    for (const schema::NamedWeight& nw : frame.weights) {
      if (iequal(nw.name, part.target_names[k]) && std::isfinite(nw.value)) w[k] = std::clamp(nw.value, 0.0f, 1.0f);
    }
  }
  return w;
}

void AvatarScene::State::relayout() {
  float total = 0;
  for (const auto& [name, u] : users) total += avatar_box(*u.avatar).sizes().x();
  if (!users.empty()) total += options.user_gap * static_cast<float>(users.size() - 1);
  float cursor = -total / 2;
  for (auto& [name, u] : users) {
    const Eigen::AlignedBox3f box = avatar_box(*u.avatar);
    const float width = box.sizes().x();
    const float centre = cursor + width / 2;
    u.offset = Eigen::Vector3f(centre - box.center().x(), 0.0f, -box.center().z());
    cursor += width + options.user_gap;
  }
}

SceneCamera frame_box(const Eigen::AlignedBox3f& box_in, float aspect, float fovy_degrees, float margin) {
  const Eigen::AlignedBox3f box =
      box_in.isEmpty() ? Eigen::AlignedBox3f(Eigen::Vector3f(-0.5f, 0.0f, -0.5f), Eigen::Vector3f(0.5f, 2.0f, 0.5f)) : box_in;
  const float fovy = fovy_degrees * static_cast<float>(M_PI) / 180.0f;
  const float tan_y = std::tan(fovy / 2), tan_x = tan_y * aspect;
  const Eigen::Vector3f half = box.sizes() / 2;
  const float fit = std::max({half.y() / tan_y, half.x() / tan_x, 0.05f});
  const float distance = fit * std::max(margin, 1.0f) + half.z();
  SceneCamera c;
  c.target = box.center();
  c.eye = c.target + Eigen::Vector3f(0.0f, 0.0f, distance);
  c.view = render::look_at(c.eye, c.target, Eigen::Vector3f::UnitY());
  const float z_near = std::max(0.01f, (distance - half.z()) * 0.1f);
  const float z_far = distance + half.z() * 4 + 10.0f;
  c.projection = render::perspective(fovy, aspect, z_near, z_far);
  return c;
}

// --- AvatarLibrary

Result<std::shared_ptr<const Avatar>> AvatarLibrary::load(const std::filesystem::path& path, const AvatarOptions& options) {
  std::string key = path.lexically_normal().string();
  if (options.bone_map) key += "|" + options.bone_map->lexically_normal().string();
  if (auto it = avatars_.find(key); it != avatars_.end()) return it->second;
  auto a = load_avatar(path, options);
  if (!a) return a.error();
  auto shared = std::make_shared<const Avatar>(std::move(a).value());
  avatars_.emplace(key, shared);
  return shared;
}

std::shared_ptr<const Avatar> AvatarLibrary::capsule_man() {
  const std::string key = "|capsule-man";
  if (auto it = avatars_.find(key); it != avatars_.end()) return it->second;
  auto shared = std::make_shared<const Avatar>(capsule_man_avatar());
  avatars_.emplace(key, shared);
  return shared;
}

// --- AvatarScene

AvatarScene::AvatarScene(SceneOptions options) : state_(std::make_unique<State>()) {
  options.user_gap = std::max(options.user_gap, 0.0f);
  if (!(options.fovy_degrees > 0 && options.fovy_degrees < 180)) options.fovy_degrees = kDefaultFovyDegrees;
  options.framing_margin = std::max(options.framing_margin, 1.0f);
  state_->options = options;
}
AvatarScene::~AvatarScene() = default;
AvatarScene::AvatarScene(AvatarScene&&) noexcept = default;
AvatarScene& AvatarScene::operator=(AvatarScene&&) noexcept = default;

const SceneOptions& AvatarScene::options() const { return state_->options; }

Status AvatarScene::add_user(const std::string& name, std::shared_ptr<const Avatar> avatar) {
  State& s = *state_;
  if (name.empty()) return Error(ErrorKind::kInvalid, kSource, "user", "expected a user name, found an empty one");
  if (s.users.count(name)) return Error(ErrorKind::kInvalid, kSource, "user", "user \"" + name + "\" is already in the scene");
  if (!avatar) return Error(ErrorKind::kInvalid, kSource, "avatar", "user \"" + name + "\": expected an avatar, found none");
  auto model = prepare_retarget(retarget_rig(*avatar));
  if (!model) return model.error().with_source(avatar->source.empty() ? std::string(kSource) : avatar->source);
  SceneUserState u;
  u.name = name;
  u.retargeter.emplace(std::move(model).value(), s.options.retarget);
  u.pose = bind_pose(*avatar);
  u.morph_weights.resize(avatar->parts.size());
  u.morphed.assign(avatar->parts.size(), false);
  for (std::size_t p = 0; p < avatar->parts.size(); ++p) {
    const SkinnedPart& part = avatar->parts[p];
    u.morph_weights[p] = part.default_weights;  // the file's own morph weights until a face says otherwise
    u.morph_weights[p].resize(part.target_names.size(), 0.0f);
    u.morphed[p] = std::any_of(u.morph_weights[p].begin(), u.morph_weights[p].end(), [](float x) { return x != 0.0f; });
  }
  u.own.resize(avatar->parts.size());
  u.avatar = std::move(avatar);
  s.users.emplace(name, std::move(u));
  s.relayout();
  return Ok{};
}

bool AvatarScene::remove_user(const std::string& name) {
  State& s = *state_;
  auto it = s.users.find(name);
  if (it == s.users.end()) return false;
  for (const auto& own : it->second.own) {
    if (own.mesh.valid()) s.graveyard.push_back(own.mesh);
  }
  if (it->second.face_attachment && s.device) it->second.face_attachment->release(*s.device);
  s.users.erase(it);
  s.relayout();
  return true;
}

bool AvatarScene::has_user(const std::string& name) const { return state_->users.count(name) != 0; }
std::size_t AvatarScene::user_count() const { return state_->users.size(); }

std::vector<std::string> AvatarScene::user_names() const {
  std::vector<std::string> names;
  names.reserve(state_->users.size());
  for (const auto& [name, u] : state_->users) names.push_back(name);
  return names;
}

std::optional<SceneUser> AvatarScene::user(const std::string& name) const {
  auto it = state_->users.find(name);
  if (it == state_->users.end()) return std::nullopt;
  const SceneUserState& u = it->second;
  SceneUser v;
  v.name = u.name;
  v.avatar = u.avatar;
  v.offset = u.offset;
  v.skeleton = u.skeleton;
  v.face = u.face;
  v.retargeted = u.retargeted;
  v.pose = u.pose;
  v.morph_weights = u.morph_weights;
  v.face_attachment = u.face_attachment ? &*u.face_attachment : nullptr;
  if (u.stats_override) {
    v.stats = *u.stats_override;
  } else {
    v.stats.body = u.body_counter.view(state_->now);
    v.stats.face = u.face_counter.view(state_->now);
  }
  return v;
}

Status AvatarScene::set_face_template(const std::string& name, std::shared_ptr<const face::FaceTemplate> t) {
  auto it = state_->users.find(name);
  if (it == state_->users.end()) return unknown_user(name);
  SceneUserState& u = it->second;
  auto made = FaceAttachment::create(t, state_->options.face);
  if (!made) return made.error();
  if (u.face_attachment && state_->device) u.face_attachment->release(*state_->device);
  u.face_template = std::move(t);
  u.face_attachment.emplace(std::move(made).value());
  if (u.face && u.face->landmarks.rows() == u.face_template->vertex_count()) (void)u.face_attachment->set_face(*u.face);
  return Ok{};
}

Status AvatarScene::set_skeleton(const std::string& name, const schema::SkeletonFrame& frame, double receive_seconds,
                                 std::optional<double> latency_ms) {
  auto it = state_->users.find(name);
  if (it == state_->users.end()) return unknown_user(name);
  SceneUserState& u = it->second;
  u.skeleton = frame;
  u.skeleton_fresh = true;
  u.body_counter.on_frame(frame.sequence, receive_seconds, latency_ms);
  state_->now = std::max(state_->now, receive_seconds);
  return Ok{};
}

Status AvatarScene::set_face(const std::string& name, const schema::FaceFrame& frame, double receive_seconds, std::optional<double> latency_ms) {
  auto it = state_->users.find(name);
  if (it == state_->users.end()) return unknown_user(name);
  SceneUserState& u = it->second;
  u.face = frame;
  u.face_fresh = true;
  u.face_counter.on_frame(frame.sequence, receive_seconds, latency_ms);
  state_->now = std::max(state_->now, receive_seconds);
  if (u.face_attachment) return u.face_attachment->set_face(frame);
  return Ok{};
}

Status AvatarScene::set_texture(const std::string& name, const schema::TextureFrame& frame) {
  auto it = state_->users.find(name);
  if (it == state_->users.end()) return unknown_user(name);
  if (it->second.face_attachment) return it->second.face_attachment->set_texture(frame);
  return Ok{};
}

Status AvatarScene::set_stats(const std::string& name, const UserStats& stats) {
  auto it = state_->users.find(name);
  if (it == state_->users.end()) return unknown_user(name);
  it->second.stats_override = stats;
  return Ok{};
}

void AvatarScene::update(double seconds) {
  State& s = *state_;
  s.now = std::max(s.now, seconds);
  for (auto& [name, u] : s.users) {
    const bool head_changed = u.face_fresh;
    if (u.skeleton_fresh && u.skeleton) u.retargeted = u.retargeter->retarget(*u.skeleton, seconds);
    if (u.skeleton_fresh || head_changed) {
      std::optional<Eigen::Quaternionf> head;
      if (u.face && u.face->landmarks.rows() > 0 && u.face->head_pose) head = u.face->head_pose->rotation.normalized();
      if (u.retargeted) {
        pose_avatar(*u.avatar, *u.retargeted, head, u.pose);
      } else if (head) {
        RetargetedPose identity;
        for (auto& q : identity.global) q.setIdentity();
        for (auto& q : identity.local) q.setIdentity();
        for (auto& x : identity.positions) x.setZero();
        pose_avatar(*u.avatar, identity, head, u.pose);
      } else {
        u.pose = bind_pose(*u.avatar);
      }
      ++u.pose_version;
    }
    if (u.face_fresh && u.face) {
      bool changed = false;
      for (std::size_t p = 0; p < u.avatar->parts.size(); ++p) {
        const SkinnedPart& part = u.avatar->parts[p];
        if (part.target_names.empty()) continue;
        std::vector<float> w = scene_morph_weights(*u.avatar, part, *u.face);
        if (w != u.morph_weights[p]) {
          u.morph_weights[p] = std::move(w);
          u.morphed[p] = std::any_of(u.morph_weights[p].begin(), u.morph_weights[p].end(), [](float x) { return x != 0.0f; });
          changed = true;
        }
      }
      if (changed) ++u.morph_version;
    }
    u.skeleton_fresh = false;
    u.face_fresh = false;
  }
}

Eigen::AlignedBox3f AvatarScene::bounds() const {
  Eigen::AlignedBox3f all;
  all.setEmpty();
  for (const auto& [name, u] : state_->users) {
    Eigen::Vector3f shift = u.offset;
    if (u.retargeted && state_->options.retarget.root_motion) shift += u.retargeted->root_translation;
    const Eigen::AlignedBox3f box = avatar_box(*u.avatar);
    all.extend(box.min() + shift);
    all.extend(box.max() + shift);
  }
  return all;
}

SceneCamera AvatarScene::default_camera(float aspect) const {
  return frame_box(bounds(), aspect > 0 && std::isfinite(aspect) ? aspect : 1.0f, state_->options.fovy_degrees, state_->options.framing_margin);
}

const SceneDrawStats& AvatarScene::last_draw() const { return state_->last; }

std::vector<HudEntry> AvatarScene::hud_entries(double now_seconds) const {
  std::vector<HudEntry> out;
  for (const auto& [name, u] : state_->users) {
    HudEntry e;
    e.user = name;
    e.avatar = u.avatar->source.empty() ? std::string("avatar") : std::filesystem::path(u.avatar->source).filename().string();
    if (u.stats_override) {
      e.stats = *u.stats_override;
    } else {
      e.stats.body = u.body_counter.view(now_seconds);
      e.stats.face = u.face_counter.view(now_seconds);
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace avateer::avatar
