// The Device front end, part 3: the checks of skinned draws and skin_positions() (program.h).
#include <string>

#include "avateer/render/device.h"
#include "device_state.h"

namespace avateer::render {

Status check_bones(const std::vector<Eigen::Matrix4f>& bones, std::size_t required, MeshHandle mesh, const char* source, const std::string& field) {
  if (bones.empty() || bones.size() > kMaxBones) {
    return Error(ErrorKind::kInvalid, source, field,
                 "expected 1 to " + std::to_string(kMaxBones) + " bone matrices, found " + std::to_string(bones.size()));
  }
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (!bones[i].allFinite()) {
      return Error(ErrorKind::kInvalid, source, field + "[" + std::to_string(i) + "]", "expected a finite matrix, found a NaN or an infinity");
    }
  }
  if (bones.size() < required) {
    return Error(ErrorKind::kInvalid, source, field,
                 "mesh " + render::to_string(mesh) + " uses joint index " + std::to_string(required - 1) + ", so expected at least " +
                     std::to_string(required) + " bone matrices, found " + std::to_string(bones.size()));
  }
  return Ok{};
}

Result<VertexPositions> Device::skin_positions(MeshHandle mesh, const std::vector<Eigen::Matrix4f>& bones) {
  constexpr const char* kSource = "render::Device::skin_positions";
  State& st = state();
  auto rec = st.meshes.get(mesh, kSource, "mesh");
  if (!rec) return rec.error();
  const MeshInfo& m = (*rec)->info;
  if (!m.has_skin) {
    return Error(ErrorKind::kInvalid, kSource, "mesh.joints", "mesh " + render::to_string(mesh) + " has no joints and weights to skin with");
  }
  if (Status s = check_bones(bones, std::size_t{m.max_joint} + 1, mesh, kSource, "bones"); !s) return s.error();
  auto skinned = st.backend->skin_positions(mesh.id - 1, m, bones);
  if (!skinned) return skinned.error();
  if (st.recording) {
    RecordedCall c;
    c.kind = CallKind::kSkinPositions;
    c.id = mesh.id;
    c.generation = mesh.generation;
    c.count = m.vertices;
    c.bones = bones.size();
    st.record(c);
  }
  return skinned;
}

}  // namespace avateer::render
