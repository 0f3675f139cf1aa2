// render/src/device_state.h — the front end's state behind Device: handle pools, the records the
// checks need, counters and the call log. Shared by device.cpp and device_draw.cpp.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "avateer/render/device.h"
#include "backend.h"
#include "handle_pool.h"

namespace avateer::render {

struct MeshRecord {
  MeshInfo info;
};

struct TextureRecord {
  TextureInfo info;
  TextureOptions options;
};

struct ProgramRecord {
  detail::ProgramInfo info;
  std::string name;
  bool builtin = false;
};

inline constexpr std::size_t kBuiltinProgramCount = 5;

struct Device::State {
  DeviceOptions options;
  std::unique_ptr<detail::BackendImpl> backend;
  detail::HandlePool<MeshHandle, MeshRecord> meshes;
  detail::HandlePool<TextureHandle, TextureRecord> textures;
  detail::HandlePool<ProgramHandle, ProgramRecord> programs;
  std::array<ProgramHandle, kBuiltinProgramCount> builtins{};
  Viewport viewport;
  DeviceStats stats;
  bool recording = false;
  std::vector<RecordedCall> calls;

  void record(const RecordedCall& call) {
    if (recording) calls.push_back(call);
  }
};

// The bones of a skinned draw or skin_positions() call (device_skinning.cpp): 1 to kMaxBones
// finite matrices, and at least `required` of them (the mesh's largest joint index + 1, or 1).
// Errors name `field` ("params.bones") or `field`[i]; `mesh` names the mesh in the message.
Status check_bones(const std::vector<Eigen::Matrix4f>& bones, std::size_t required, MeshHandle mesh, const char* source, const std::string& field);

}  // namespace avateer::render
