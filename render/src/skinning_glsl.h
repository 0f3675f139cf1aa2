// render/src/skinning_glsl.h — the one GLSL implementation of linear-blend skinning (program.h).
//
// Spliced after "#version 330 core" and before main() by the skinned built-in programs
// (program.cpp) and by the transform-feedback readback (gl_skinning.cpp), so the code that
// Device::skin_positions() checks is the code that draws. It declares
//   layout(location = 4) in uvec4 a_joints;
//   layout(location = 5) in vec4 a_weights;
//   layout(std140) uniform Bones { mat4 u_bones[kMaxBones]; };
//   mat4 skin_matrix();                 // S = sum_k a_weights[k] * u_bones[a_joints[k]]
//   vec3 skin_position(mat4 s, vec3 p); // (s * (p, 1)).xyz
//   vec3 skin_normal(mat4 s, vec3 n);   // normalize(mat3(s) * n), or n where that is zero
#pragma once

#include <string>

namespace avateer::render::detail {

std::string skinning_glsl();

}  // namespace avateer::render::detail
