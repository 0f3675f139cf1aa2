// The Bones uniform buffer and the transform-feedback readback of skinned positions.
#include "gl_skinning.h"

#include <string>

#include "skinning_glsl.h"

namespace avateer::render::detail {
namespace {

// std140 lays out mat4 u_bones[] as column-major 64-byte matrices: Eigen's own layout.
static_assert(sizeof(Eigen::Matrix4f) == 16 * sizeof(float), "bones must be tightly packed");
constexpr GLsizeiptr kBoneBytes = sizeof(Eigen::Matrix4f);

constexpr const char* kFeedbackVarying = "v_skinned";

ProgramSource feedback_source() {
  std::string vertex = "#version 330 core\nlayout(location = 0) in vec3 a_position;\n";
  vertex += skinning_glsl();
  vertex += R"(out vec3 v_skinned;
void main() {
  v_skinned = skin_position(skin_matrix(), a_position);
  gl_Position = vec4(v_skinned, 1.0);
}
)";
  // Never run (the rasterizer is discarded), but some drivers want a complete program.
  std::string fragment = "#version 330 core\nout vec4 frag_color;\nvoid main() { frag_color = vec4(1.0); }\n";
  return {"skin_positions (transform feedback)", vertex, fragment};
}

}  // namespace

void GlSkinning::bind_bones(const std::vector<Eigen::Matrix4f>& bones) {
  if (!bones_buffer_) {
    glGenBuffers(1, &bones_buffer_);
    glBindBuffer(GL_UNIFORM_BUFFER, bones_buffer_);
    glBufferData(GL_UNIFORM_BUFFER, static_cast<GLsizeiptr>(kMaxBones) * kBoneBytes, nullptr, GL_DYNAMIC_DRAW);
  }
  glBindBufferBase(GL_UNIFORM_BUFFER, kBonesBinding, bones_buffer_);  // also binds GL_UNIFORM_BUFFER
  glBufferSubData(GL_UNIFORM_BUFFER, 0, static_cast<GLsizeiptr>(bones.size()) * kBoneBytes, bones.data()->data());
}

Result<VertexPositions> GlSkinning::skin_positions(GLuint vao, GLsizei vertices, const std::vector<Eigen::Matrix4f>& bones) {
  if (!feedback_.program) {
    auto made = compile_gl_program(feedback_source(), kFeedbackVarying);
    if (!made) return made.error();
    feedback_ = *made;
  }
  bind_bones(bones);
  const auto bytes = static_cast<GLsizeiptr>(sizeof(float) * 3 * static_cast<std::size_t>(vertices));
  GLuint captured = 0;
  glGenBuffers(1, &captured);
  glBindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, captured);
  glBufferData(GL_TRANSFORM_FEEDBACK_BUFFER, bytes, nullptr, GL_STREAM_READ);
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, captured);

  GLuint query = 0;
  glGenQueries(1, &query);
  glUseProgram(feedback_.program);
  glBindVertexArray(vao);
  glEnable(GL_RASTERIZER_DISCARD);
  glBeginQuery(GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN, query);
  glBeginTransformFeedback(GL_POINTS);
  glDrawArrays(GL_POINTS, 0, vertices);  // one output per vertex, in vertex order
  glEndTransformFeedback();
  glEndQuery(GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN);
  glDisable(GL_RASTERIZER_DISCARD);
  glBindVertexArray(0);
  GLuint written = 0;
  glGetQueryObjectuiv(query, GL_QUERY_RESULT, &written);
  glDeleteQueries(1, &query);

  VertexPositions positions(vertices, 3);
  glGetBufferSubData(GL_TRANSFORM_FEEDBACK_BUFFER, 0, bytes, positions.data());
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0);
  glBindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, 0);
  glDeleteBuffers(1, &captured);
  if (written != static_cast<GLuint>(vertices)) {
    return Error(ErrorKind::kUnsupported, "render::Device::skin_positions", "transform feedback",
                 "expected " + std::to_string(vertices) + " vertices captured, the driver wrote " + std::to_string(written));
  }
  return positions;
}

void GlSkinning::release() {
  if (bones_buffer_) glDeleteBuffers(1, &bones_buffer_);
  if (feedback_.program) glDeleteProgram(feedback_.program);
  bones_buffer_ = 0;
  feedback_ = GlProgram{};
}

}  // namespace avateer::render::detail
