// avateer/render/program.h — GPU programs: the GLSL interface every program shares, and the
// built-in programs.
//
// A program is a GLSL 3.30 core vertex shader plus fragment shader, compiled and linked by
// Device::create_program(). Every program talks to the Device through the same names, so that any
// mesh can be drawn with any program that needs only what the mesh has:
//
//   vertex inputs (bound to fixed locations before linking; a `layout(location = ...)` in the
//   source must agree):
//     location 0  in vec3 a_position;   MeshData::positions (model units)
//     location 1  in vec3 a_normal;     MeshData::normals
//     location 2  in vec2 a_uv;         MeshData::uvs (glTF convention, v down; see mesh.h)
//     location 3  in vec4 a_color;      MeshData::colors, RGBA; (1, 1, 1, 1) when the mesh has none
//     location 4  in uvec4 a_joints;    MeshData::joints (uploaded as unsigned shorts, read as
//                                       integers: declare it uvec4 or ivec4, never vec4)
//     location 5  in vec4 a_weights;    MeshData::weights
//   uniforms (set by every draw when the program declares and uses them):
//     mat4 u_mvp;            DrawParams::mvp, model to clip space
//     mat4 u_model_view;     DrawParams::model_view, model to eye (camera) space
//     mat3 u_normal_matrix;  inverse transpose of model_view's upper-left 3 x 3 (for normals)
//     vec4 u_color;          DrawParams::color, RGBA
//     sampler2D u_texture;   DrawParams::texture, on texture unit 0
//   the uniform block of bone matrices, for skinning (set by every draw when the program uses it):
//     layout(std140) uniform Bones { mat4 u_bones[kMaxBones]; };   DrawParams::bones
//   bound to uniform buffer binding point kBonesBinding by the Device after linking (GLSL 3.30 has
//   no layout(binding = ...)). A program that declares a block named Bones must declare exactly
//   this one (kMaxBones * 64 = 16384 bytes), or create_program() refuses it (field "Bones").
//
// A program that uses a_normal, a_uv, a_joints or a_weights (after the GLSL compiler's dead-code
// removal) can only draw meshes that have normals, uvs or a skin; one that uses u_texture needs a
// texture in every draw; one that uses Bones needs 1 to kMaxBones bones in every draw, and more
// bones than the mesh's largest joint index (MeshInfo::max_joint). The Device checks this on each
// draw and returns an Error instead of drawing garbage.
//
// Linear-blend skinning (kSkinnedLambert, kSkinnedTextured, and Device::skin_positions(), which
// all run one GLSL function, so the readback checks the code that draws). For vertex i with
// joints j_k and weights w_k (k = 0..3) and the bones B (model -> model, column vectors):
//     S_i = sum_k w_k * B[j_k]                      (a 4 x 4 matrix)
//     position' = (S_i * (p, 1)).xyz                 (then u_mvp * (position', 1))
//               = sum_k w_k * (B[j_k] * (p, 1)).xyz
//     normal'   = normalize(mat3(S_i) * n)           (then u_normal_matrix * normal')
// Bones are meant to be affine; their bottom row is ignored (w is dropped). The normal rule is exact where S_i is a rotation times a uniform
// scale (a vertex following one rigid, uniformly scaled joint, or joints that agree); under
// non-uniform scale or between diverging joints it is the usual LBS approximation (the exact
// normal would need the inverse transpose of S_i per vertex). A vertex whose S_i maps its normal
// to zero keeps its unskinned normal.
//
//   ProgramSource src{"flat_red", kMyVertexShader, kMyFragmentShader};
//   Result<ProgramHandle> p = device.create_program(src);
//   if (!p) log(p.error().message());   // names the stage and carries the GL info log
//
// Built-in programs (Device::builtin_program()) all compute
//   colour = u_color * a_color [* texture(u_texture, a_uv)] [* lighting]
// and output it with its alpha, so blending (DrawParams::blend) works with all of them.
//
// Thread safety: plain values and pure functions.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace avateer::render {

// The GLSL sources of one program. `name` labels the program in errors and logs.
struct ProgramSource {
  std::string name;
  std::string vertex;    // GLSL, starting with "#version 330 core"
  std::string fragment;  // GLSL, starting with "#version 330 core"
};

enum class BuiltinProgram {
  kUnlitColor,       // u_color * a_color. Needs positions only.
  kTextured,         // u_color * a_color * texture(u_texture, a_uv). Needs uvs and a texture.
  kLambert,          // u_color * a_color * (kLambertAmbient + (1 - kLambertAmbient) * max(n.l, 0)),
                     // n the eye-space normal, l = kLambertLightDirectionEye. Needs normals.
  kSkinnedLambert,   // kLambert on the skinned positions and normals (see above). Needs normals,
                     // a skin (joints, weights) and DrawParams::bones.
  kSkinnedTextured,  // u_color * a_color * texture(u_texture, a_uv) * the Lambert factor, on the
                     // skinned positions and normals. Needs normals, uvs, a skin, a texture and bones.
};

const char* to_string(BuiltinProgram p);

// The Lambert program's fixed light: a directional light in EYE space (the camera looks down -Z,
// +Y up), given as the unit vector from the surface toward the light: to the right of, above and
// behind the viewer, so that surfaces facing the camera are lit but still show their shape.
// (0.48^2 + 0.6^2 + 0.64^2 = 1 exactly.)
inline constexpr std::array<float, 3> kLambertLightDirectionEye = {0.48f, 0.6f, 0.64f};
// The fraction of the base colour a surface keeps when it faces away from the light.
inline constexpr float kLambertAmbient = 0.25f;

// The most bone matrices one skinned draw may use: 256 mat4 = 16 KiB, the uniform block size every
// OpenGL 3.3 implementation supports (GL_MAX_UNIFORM_BLOCK_SIZE >= 16384).
inline constexpr std::size_t kMaxBones = 256;
// The uniform buffer binding point the Bones block is bound to.
inline constexpr unsigned kBonesBinding = 0;

// The sources the Device compiles for a built-in program: a starting point for custom programs.
ProgramSource builtin_program_source(BuiltinProgram p);

}  // namespace avateer::render
