// AvatarScene's state, shared by scene.cpp (users, update, layout, camera) and scene_gpu.cpp (draw).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/scene.h"

namespace avateer::avatar {

struct SceneUserState {
  std::string name;
  std::shared_ptr<const Avatar> avatar;
  std::optional<Retargeter> retargeter;
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();

  std::optional<schema::SkeletonFrame> skeleton;
  bool skeleton_fresh = false;
  std::optional<schema::FaceFrame> face;
  bool face_fresh = false;
  std::optional<RetargetedPose> retargeted;
  AvatarPose pose;
  std::uint64_t pose_version = 1;  // bumped whenever `pose` changes

  std::vector<std::vector<float>> morph_weights;  // per part, K each
  std::vector<bool> morphed;                      // per part: some weight is not zero
  std::uint64_t morph_version = 1;                // bumped whenever the weights change

  std::shared_ptr<const face::FaceTemplate> face_template;
  std::optional<FaceAttachment> face_attachment;

  StreamCounter body_counter, face_counter;
  std::optional<UserStats> stats_override;

  // GPU, per part: the user's own copy (morphed and/or CPU-skinned), or none.
  struct OwnMesh {
    render::MeshHandle mesh;
    bool skinned_on_gpu = false;      // has joints/weights (a morphed copy the GPU skins)
    std::uint64_t morph_version = 0;  // of the positions uploaded
    std::uint64_t pose_version = 0;   // CPU-skinned: of the pose uploaded
  };
  std::vector<OwnMesh> own;
};

struct AvatarScene::State {
  SceneOptions options;
  std::map<std::string, SceneUserState> users;
  double now = 0;

  // GPU, on `device` (see scene.h "Ownership").
  render::Device* device = nullptr;
  struct AssetMeshes {
    std::weak_ptr<const Avatar> avatar;
    std::vector<render::MeshHandle> parts;  // the bind meshes (skinned parts with their skin)
  };
  std::map<const Avatar*, AssetMeshes> assets;
  std::vector<render::MeshHandle> graveyard;  // meshes of removed users, destroyed at the next draw
  SceneDrawStats last;
  // Reused by every draw, so that the per-frame loop does not allocate once sizes are reached.
  render::DrawParams params;
  render::VertexPositions scratch_positions;
  render::VertexNormals scratch_normals;

  void relayout();
};

// The morph weights of a part from a FaceFrame's expression weights (scene.h "Expressions").
std::vector<float> scene_morph_weights(const Avatar& avatar, const SkinnedPart& part, const schema::FaceFrame& frame);

}  // namespace avateer::avatar
