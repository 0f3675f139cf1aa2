#include "gl_program.h"

#include <string>

namespace avateer::render::detail {
namespace {

std::string shader_log(GLuint shader) {
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
  if (length > 0) glGetShaderInfoLog(shader, length, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log.empty() ? "(the driver gave no info log)" : log;
}

std::string program_log(GLuint program) {
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
  if (length > 0) glGetProgramInfoLog(program, length, nullptr, log.data());
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log.empty() ? "(the driver gave no info log)" : log;
}

Result<GLuint> compile(GLenum stage, const std::string& text, const std::string& label, const char* stage_name) {
  if (text.empty()) return Error(ErrorKind::kInvalid, label, stage_name, "the source is empty");
  const GLuint shader = glCreateShader(stage);
  if (!shader) return Error(ErrorKind::kUnsupported, label, stage_name, "glCreateShader failed");
  const char* src = text.c_str();
  const auto length = static_cast<GLint>(text.size());
  glShaderSource(shader, 1, &src, &length);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string log = shader_log(shader);
    glDeleteShader(shader);
    return Error(ErrorKind::kInvalid, label, stage_name, "compile failed: " + log);
  }
  return shader;
}

// a_joints must be an integer vector (uvec4 or ivec4).
Status check_joints_type(GLuint program, const std::string& label) {
  GLint count = 0;
  glGetProgramiv(program, GL_ACTIVE_ATTRIBUTES, &count);
  for (GLint i = 0; i < count; ++i) {
    char name[64] = {};
    GLint size = 0;
    GLenum type = 0;
    glGetActiveAttrib(program, static_cast<GLuint>(i), sizeof name, nullptr, &size, &type, name);
    if (std::string(name) != "a_joints") continue;
    if (type == GL_UNSIGNED_INT_VEC4 || type == GL_INT_VEC4) return Ok{};
    return Error(ErrorKind::kInvalid, label, "a_joints",
                 "expected `in uvec4 a_joints` (or ivec4: the joints are integers), found GL type " + std::to_string(type));
  }
  return Ok{};
}

}  // namespace

Result<GlProgram> compile_gl_program(const ProgramSource& source, const char* feedback_varying) {
  const std::string label = "render program '" + source.name + "'";
  auto vs = compile(GL_VERTEX_SHADER, source.vertex, label, "vertex shader");
  if (!vs) return vs.error();
  auto fs = compile(GL_FRAGMENT_SHADER, source.fragment, label, "fragment shader");
  if (!fs) {
    glDeleteShader(*vs);
    return fs.error();
  }
  GlProgram p;
  p.program = glCreateProgram();
  glAttachShader(p.program, *vs);
  glAttachShader(p.program, *fs);
  glBindAttribLocation(p.program, static_cast<GLuint>(VertexAttribute::kPosition), "a_position");
  glBindAttribLocation(p.program, static_cast<GLuint>(VertexAttribute::kNormal), "a_normal");
  glBindAttribLocation(p.program, static_cast<GLuint>(VertexAttribute::kUv), "a_uv");
  glBindAttribLocation(p.program, static_cast<GLuint>(VertexAttribute::kColor), "a_color");
  glBindAttribLocation(p.program, static_cast<GLuint>(VertexAttribute::kJoints), "a_joints");
  glBindAttribLocation(p.program, static_cast<GLuint>(VertexAttribute::kWeights), "a_weights");
  if (feedback_varying) glTransformFeedbackVaryings(p.program, 1, &feedback_varying, GL_INTERLEAVED_ATTRIBS);
  glLinkProgram(p.program);
  glDetachShader(p.program, *vs);
  glDetachShader(p.program, *fs);
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(p.program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string log = program_log(p.program);
    glDeleteProgram(p.program);
    return Error(ErrorKind::kInvalid, label, "link", "link failed: " + log);
  }
  // A `layout(location = ...)` that disagrees with the fixed locations would silently read the
  // wrong buffer: refuse it.
  const struct {
    const char* name;
    VertexAttribute where;
  } inputs[] = {{"a_position", VertexAttribute::kPosition}, {"a_normal", VertexAttribute::kNormal}, {"a_uv", VertexAttribute::kUv},
                {"a_color", VertexAttribute::kColor},       {"a_joints", VertexAttribute::kJoints}, {"a_weights", VertexAttribute::kWeights}};
  for (const auto& in : inputs) {
    const GLint location = glGetAttribLocation(p.program, in.name);
    if (location >= 0 && location != static_cast<GLint>(in.where)) {
      glDeleteProgram(p.program);
      return Error(ErrorKind::kInvalid, label, in.name,
                   "expected location " + std::to_string(static_cast<int>(in.where)) + ", found " + std::to_string(location));
    }
  }
  p.info.uses_normals = glGetAttribLocation(p.program, "a_normal") >= 0;
  p.info.uses_uvs = glGetAttribLocation(p.program, "a_uv") >= 0;
  p.info.uses_colors = glGetAttribLocation(p.program, "a_color") >= 0;
  p.info.uses_joints = glGetAttribLocation(p.program, "a_joints") >= 0;
  p.info.uses_weights = glGetAttribLocation(p.program, "a_weights") >= 0;
  if (p.info.uses_joints) {
    // The joints are uploaded as integers (glVertexAttribIPointer): a float input would read garbage.
    if (Status s = check_joints_type(p.program, label); !s) {
      glDeleteProgram(p.program);
      return s.error();
    }
  }
  const GLuint bones = glGetUniformBlockIndex(p.program, "Bones");
  if (bones != GL_INVALID_INDEX) {
    GLint bytes = 0;
    glGetActiveUniformBlockiv(p.program, bones, GL_UNIFORM_BLOCK_DATA_SIZE, &bytes);
    constexpr GLint kExpected = static_cast<GLint>(kMaxBones * 16 * sizeof(float));
    if (bytes != kExpected) {
      glDeleteProgram(p.program);
      return Error(ErrorKind::kInvalid, label, "Bones",
                   "expected the block `layout(std140) uniform Bones { mat4 u_bones[" + std::to_string(kMaxBones) + "]; }` of " +
                       std::to_string(kExpected) + " bytes, found " + std::to_string(bytes) + " bytes");
    }
    glUniformBlockBinding(p.program, bones, kBonesBinding);
    p.info.uses_bones = true;
  }
  p.u_mvp = glGetUniformLocation(p.program, "u_mvp");
  p.u_model_view = glGetUniformLocation(p.program, "u_model_view");
  p.u_normal_matrix = glGetUniformLocation(p.program, "u_normal_matrix");
  p.u_color = glGetUniformLocation(p.program, "u_color");
  p.u_texture = glGetUniformLocation(p.program, "u_texture");
  p.info.uses_texture = p.u_texture >= 0;
  if (p.u_texture >= 0) {
    GLint previous = 0;
    glGetIntegerv(GL_CURRENT_PROGRAM, &previous);
    glUseProgram(p.program);
    glUniform1i(p.u_texture, 0);
    glUseProgram(static_cast<GLuint>(previous));
  }
  return p;
}

}  // namespace avateer::render::detail
