// The built-in programs' GLSL. Their interface is the one program.h documents.
#include "avateer/render/program.h"

#include <cstdio>
#include <string>

#include "skinning_glsl.h"

namespace avateer::render {

const char* to_string(BuiltinProgram p) {
  switch (p) {
    case BuiltinProgram::kUnlitColor: return "unlit_color";
    case BuiltinProgram::kTextured: return "textured";
    case BuiltinProgram::kLambert: return "lambert";
    case BuiltinProgram::kSkinnedLambert: return "skinned_lambert";
    case BuiltinProgram::kSkinnedTextured: return "skinned_textured";
  }
  return "unknown";
}

namespace {

std::string glsl_float(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  std::string s(buf);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

constexpr const char* kUnlitVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 3) in vec4 a_color;
uniform mat4 u_mvp;
out vec4 v_color;
void main() {
  v_color = a_color;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

constexpr const char* kUnlitFragment = R"(#version 330 core
in vec4 v_color;
uniform vec4 u_color;
out vec4 frag_color;
void main() {
  frag_color = u_color * v_color;
}
)";

constexpr const char* kTexturedVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;
uniform mat4 u_mvp;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

constexpr const char* kTexturedFragment = R"(#version 330 core
in vec2 v_uv;
in vec4 v_color;
uniform vec4 u_color;
uniform sampler2D u_texture;
out vec4 frag_color;
void main() {
  frag_color = u_color * v_color * texture(u_texture, v_uv);
}
)";

constexpr const char* kLambertVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 3) in vec4 a_color;
uniform mat4 u_mvp;
uniform mat3 u_normal_matrix;
out vec3 v_normal;
out vec4 v_color;
void main() {
  v_normal = u_normal_matrix * a_normal;
  v_color = a_color;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

// The light constants are spliced in from program.h.
constexpr const char* kLambertFragmentHead = R"(#version 330 core
in vec3 v_normal;
in vec4 v_color;
uniform vec4 u_color;
out vec4 frag_color;
)";

constexpr const char* kLambertFragmentBody = R"(void main() {
  vec3 n = normalize(v_normal);
  float k = kAmbient + (1.0 - kAmbient) * max(dot(n, kLight), 0.0);
  vec4 base = u_color * v_color;
  frag_color = vec4(base.rgb * k, base.a);
}
)";

// The skinning snippet; kMaxBones is spliced in by skinning_glsl().
constexpr const char* kSkinningHead = R"(// Linear-blend skinning (avateer render; see program.h).
layout(location = 4) in uvec4 a_joints;
layout(location = 5) in vec4 a_weights;
)";

constexpr const char* kSkinningFunctions = R"(mat4 skin_matrix() {
  return a_weights.x * u_bones[a_joints.x] + a_weights.y * u_bones[a_joints.y] +
         a_weights.z * u_bones[a_joints.z] + a_weights.w * u_bones[a_joints.w];
}
vec3 skin_position(mat4 s, vec3 p) {
  return (s * vec4(p, 1.0)).xyz;
}
vec3 skin_normal(mat4 s, vec3 n) {
  vec3 m = mat3(s) * n;
  float len = length(m);
  return len > 0.0 ? m / len : n;
}
)";

// The skinned programs' vertex shader: `textured` adds the uvs.
std::string skinned_vertex(bool textured) {
  std::string v =
      "#version 330 core\n"
      "layout(location = 0) in vec3 a_position;\n"
      "layout(location = 1) in vec3 a_normal;\n";
  if (textured) v += "layout(location = 2) in vec2 a_uv;\n";
  v += "layout(location = 3) in vec4 a_color;\n";
  v += detail::skinning_glsl();
  v += R"(uniform mat4 u_mvp;
uniform mat3 u_normal_matrix;
out vec3 v_normal;
out vec4 v_color;
)";
  if (textured) v += "out vec2 v_uv;\n";
  v += R"(void main() {
  mat4 skin = skin_matrix();
  v_normal = u_normal_matrix * skin_normal(skin, a_normal);
  v_color = a_color;
)";
  if (textured) v += "  v_uv = a_uv;\n";
  v += R"(  gl_Position = u_mvp * vec4(skin_position(skin, a_position), 1.0);
}
)";
  return v;
}

constexpr const char* kLambertTexturedFragmentHead = R"(#version 330 core
in vec3 v_normal;
in vec4 v_color;
in vec2 v_uv;
uniform vec4 u_color;
uniform sampler2D u_texture;
out vec4 frag_color;
)";

constexpr const char* kLambertTexturedFragmentBody = R"(void main() {
  vec3 n = normalize(v_normal);
  float k = kAmbient + (1.0 - kAmbient) * max(dot(n, kLight), 0.0);
  vec4 base = u_color * v_color * texture(u_texture, v_uv);
  frag_color = vec4(base.rgb * k, base.a);
}
)";

// The Lambert fragment shader (kLambert, kSkinnedLambert) or its textured form (kSkinnedTextured).
std::string lambert_fragment(bool textured) {
  const auto& l = kLambertLightDirectionEye;
  std::string fragment = textured ? kLambertTexturedFragmentHead : kLambertFragmentHead;
  fragment += "const vec3 kLight = vec3(" + glsl_float(l[0]) + ", " + glsl_float(l[1]) + ", " + glsl_float(l[2]) + ");\n";
  fragment += "const float kAmbient = " + glsl_float(kLambertAmbient) + ";\n";
  fragment += textured ? kLambertTexturedFragmentBody : kLambertFragmentBody;
  return fragment;
}

}  // namespace

namespace detail {

std::string skinning_glsl() {
  std::string s = kSkinningHead;
  s += "layout(std140) uniform Bones {\n  mat4 u_bones[" + std::to_string(kMaxBones) + "];\n};\n";
  s += kSkinningFunctions;
  return s;
}

}  // namespace detail

ProgramSource builtin_program_source(BuiltinProgram p) {
  switch (p) {
    case BuiltinProgram::kUnlitColor: return {to_string(p), kUnlitVertex, kUnlitFragment};
    case BuiltinProgram::kTextured: return {to_string(p), kTexturedVertex, kTexturedFragment};
    case BuiltinProgram::kLambert: return {to_string(p), kLambertVertex, lambert_fragment(false)};
    case BuiltinProgram::kSkinnedLambert: return {to_string(p), skinned_vertex(false), lambert_fragment(false)};
    case BuiltinProgram::kSkinnedTextured: return {to_string(p), skinned_vertex(true), lambert_fragment(true)};
  }
  return {};
}

}  // namespace avateer::render
