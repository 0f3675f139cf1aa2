// AvatarScene::draw (scene.h "Drawing"): the per-asset bind meshes, the per-user morphed or
// CPU-skinned copies, the skinned draws with bones, the rigid parts and the faces.
#include <algorithm>
#include <set>
#include <span>
#include <utility>

#include "avateer/avatar_runtime/skinning.h"
#include "scene_state.h"

namespace avateer::avatar {
namespace {

render::MeshData part_mesh(const SkinnedPart& part, bool with_skin) {
  render::MeshData m;
  m.positions = part.positions;
  m.normals = part.normals;
  if (with_skin) {
    m.joints = part.joints;
    m.weights = part.weights;
  }
  m.indices = part.indices;
  return m;
}

// The part's bind positions and normals with the user's morph weights (skinning.h's morph step:
// positions + sum_k w_k deltas_k; normals likewise with the normal deltas, renormalised).
void morph_part(const SkinnedPart& part, const std::vector<float>& w, render::VertexPositions& positions, render::VertexNormals& normals) {
  positions = part.positions;
  normals = part.normals;
  bool normals_moved = false;
  for (std::size_t k = 0; k < w.size() && k < part.target_deltas.size(); ++k) {
    if (w[k] == 0.0f) continue;
    if (part.target_deltas[k].rows() == positions.rows()) positions += w[k] * part.target_deltas[k];
    if (k < part.target_normal_deltas.size() && part.target_normal_deltas[k].rows() == normals.rows()) {
      normals += w[k] * part.target_normal_deltas[k];
      normals_moved = true;
    }
  }
  if (normals_moved) {
    for (Eigen::Index i = 0; i < normals.rows(); ++i) {
      const float len = normals.row(i).norm();
      if (len > 0) normals.row(i) /= len;
    }
  }
}

}  // namespace

void AvatarScene::release(render::Device& device) {
  State& s = *state_;
  if (s.device != &device) return;
  for (auto& [key, a] : s.assets) {
    for (const auto& m : a.parts) {
      if (device.alive(m)) (void)device.destroy(m);
    }
  }
  s.assets.clear();
  for (const auto& m : s.graveyard) {
    if (device.alive(m)) (void)device.destroy(m);
  }
  s.graveyard.clear();
  for (auto& [name, u] : s.users) {
    for (auto& own : u.own) {
      if (device.alive(own.mesh)) (void)device.destroy(own.mesh);
      own = {};
    }
    if (u.face_attachment) u.face_attachment->release(device);
  }
  s.device = nullptr;
}

Status AvatarScene::draw(render::Device& device, const SceneCamera& camera) {
  State& s = *state_;
  SceneDrawStats stats;
  std::optional<Error> first_error;
  auto note = [&](const Status& st) {
    if (!st && !first_error) first_error = st.error();
    return st.ok();
  };

  if (s.device != &device) {  // a new Device: nothing of ours lives there
    s.device = &device;
    s.assets.clear();
    s.graveyard.clear();
    for (auto& [name, u] : s.users) {
      for (auto& own : u.own) own = {};
    }
  }
  for (const auto& m : s.graveyard) {
    if (device.alive(m)) (void)device.destroy(m);
  }
  s.graveyard.clear();
  // Assets no user draws any more.
  std::set<const Avatar*> in_use;
  for (const auto& [name, u] : s.users) in_use.insert(u.avatar.get());
  for (auto it = s.assets.begin(); it != s.assets.end();) {
    if (!in_use.count(it->first) || it->second.avatar.expired()) {
      for (const auto& m : it->second.parts) {
        if (device.alive(m)) (void)device.destroy(m);
      }
      it = s.assets.erase(it);
    } else {
      ++it;
    }
  }

  if (s.options.clear) note(device.clear({.color = s.options.background}));
  const render::ProgramHandle skinned = device.builtin_program(render::BuiltinProgram::kSkinnedLambert);
  const render::ProgramHandle lambert = device.builtin_program(render::BuiltinProgram::kLambert);

  for (auto& [name, u] : s.users) {
    const Avatar& avatar = *u.avatar;
    ++stats.users;
    Eigen::Matrix4f placement = Eigen::Matrix4f::Identity();
    placement.topRightCorner<3, 1>() = u.offset;
    auto& asset = s.assets[u.avatar.get()];
    if (asset.parts.size() != avatar.parts.size()) {
      asset.avatar = u.avatar;
      asset.parts.assign(avatar.parts.size(), render::MeshHandle{});
    }
    for (std::size_t p = 0; p < avatar.parts.size(); ++p) {
      const SkinnedPart& part = avatar.parts[p];
      // Every part is skinned: a rigid one by the one matrix world[node] (avatar.h).
      const std::span<const Eigen::Matrix4f> bones = part_joint_matrices(u.pose, part);
      if (bones.empty()) continue;  // a skin the pose does not have: nothing sensible to draw
      const bool gpu = s.options.gpu_skinning && bones.size() <= render::kMaxBones;
      const bool morph = u.morphed[p];
      render::DrawParams& params = s.params;
      params.color = part.base_color;
      params.cull_back_faces = s.options.cull_back_faces;
      params.model_view = camera.view * placement;
      params.mvp = camera.projection * params.model_view;
      params.bones.clear();

      render::MeshHandle mesh;
      SceneUserState::OwnMesh& own = u.own[p];
      if (!gpu || morph) {
        // The user's own copy: morphed bind positions skinned by the GPU, or skinned on the CPU.
        if (own.mesh.valid() && (!device.alive(own.mesh) || own.skinned_on_gpu != gpu)) {
          if (device.alive(own.mesh)) (void)device.destroy(own.mesh);
          own = {};
        }
        if (!own.mesh.valid()) {
          auto made = device.create_mesh(part_mesh(part, gpu));
          if (!made) {
            note(made.error());
            continue;
          }
          own.mesh = *made;
          own.skinned_on_gpu = gpu;
          own.morph_version = 0;
          own.pose_version = 0;
          ++stats.meshes_created;
        }
        if (gpu) {
          if (own.morph_version != u.morph_version) {
            morph_part(part, u.morph_weights[p], s.scratch_positions, s.scratch_normals);
            if (!note(device.update_positions(own.mesh, s.scratch_positions))) continue;
            if (!note(device.update_normals(own.mesh, s.scratch_normals))) continue;
            own.morph_version = u.morph_version;
          }
        } else if (own.pose_version != u.pose_version || own.morph_version != u.morph_version) {
          const std::span<const float> w(u.morph_weights[p]);
          s.scratch_positions.resize(part.positions.rows(), 3);
          s.scratch_normals.resize(part.positions.rows(), 3);
          skin_positions(part, bones, w, std::span<float>(s.scratch_positions.data(), static_cast<std::size_t>(s.scratch_positions.size())));
          skin_normals(part, bones, w, std::span<float>(s.scratch_normals.data(), static_cast<std::size_t>(s.scratch_normals.size())));
          if (!note(device.update_positions(own.mesh, s.scratch_positions))) continue;
          if (!note(device.update_normals(own.mesh, s.scratch_normals))) continue;
          own.pose_version = u.pose_version;
          own.morph_version = u.morph_version;
        }
        mesh = own.mesh;
        if (morph) ++stats.morphed;
      } else {
        if (own.mesh.valid()) {  // no longer morphed: back to the shared mesh
          if (device.alive(own.mesh)) (void)device.destroy(own.mesh);
          own = {};
        }
        if (!device.alive(asset.parts[p])) {
          auto made = device.create_mesh(part_mesh(part, true));
          if (!made) {
            note(made.error());
            continue;
          }
          asset.parts[p] = *made;
          ++stats.meshes_created;
        }
        mesh = asset.parts[p];
      }

      render::ProgramHandle program = lambert;
      if (gpu) {
        program = skinned;
        params.bones.assign(bones.begin(), bones.end());  // reuses the vector's storage
        stats.max_bones = std::max(stats.max_bones, bones.size());
      }
      if (!note(device.draw(mesh, program, params))) continue;
      ++stats.part_draws;
      if (gpu) {
        ++stats.gpu_skinned;
      } else {
        ++stats.cpu_skinned;
      }
      if (!part.skin) ++stats.rigid;
    }
    if (s.options.draw_faces && u.face_attachment && u.face_attachment->visible()) {
      const FacePlacement placed =
          face_placement(avatar, u.pose, u.face_attachment->face_template(), s.options.face, u.face_attachment->clearance(avatar));
      if (note(u.face_attachment->draw(device, placed, placement, camera.view, camera.projection))) ++stats.faces;
    }
  }
  s.last = stats;
  if (first_error) return *first_error;
  return Ok{};
}

}  // namespace avateer::avatar
