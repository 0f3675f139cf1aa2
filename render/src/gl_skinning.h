// render/src/gl_skinning.h — the GL side of skinning (program.h): the Bones uniform buffer that
// every skinned draw fills, and the transform-feedback readback behind Device::skin_positions().
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/render/mesh.h"
#include "gl.h"
#include "gl_program.h"

namespace avateer::render::detail {

// One per GL backend. Every member function needs the backend's context current; GL errors are
// left pending for the caller's gl_status().
class GlSkinning {
 public:
  // Copies `bones` (1 to kMaxBones matrices) into the uniform buffer, made at first use with room
  // for kMaxBones, and binds it to kBonesBinding.
  void bind_bones(const std::vector<Eigen::Matrix4f>& bones);

  // The skinned positions of the `vertices` vertices of `vao` (a mesh with a skin): the shared
  // skinning GLSL in a vertex shader whose output is captured by transform feedback, the
  // rasterizer discarded. The program is compiled at first use.
  Result<VertexPositions> skin_positions(GLuint vao, GLsizei vertices, const std::vector<Eigen::Matrix4f>& bones);

  // Deletes the GL objects (before the context goes).
  void release();

 private:
  GLuint bones_buffer_ = 0;
  GlProgram feedback_;  // program 0 until first used
};

}  // namespace avateer::render::detail
