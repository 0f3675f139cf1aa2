// render/src/gl_program.h — compiling and linking GLSL programs (see program.h for the interface).
#pragma once

#include "avateer/data_schema/result.h"
#include "avateer/render/program.h"
#include "backend.h"
#include "gl.h"

namespace avateer::render::detail {

struct GlProgram {
  GLuint program = 0;
  GLint u_mvp = -1;
  GLint u_model_view = -1;
  GLint u_normal_matrix = -1;
  GLint u_color = -1;
  GLint u_texture = -1;
  ProgramInfo info;
};

// Compiles both stages and links them, with the vertex inputs bound to their fixed locations and
// the Bones block (if used) bound to kBonesBinding. On failure nothing is left allocated and the
// Error (kInvalid) names the program, the stage and carries the info log. `feedback_varying`, when
// given, is the one vertex output captured by transform feedback (set before linking).
Result<GlProgram> compile_gl_program(const ProgramSource& source, const char* feedback_varying = nullptr);

}  // namespace avateer::render::detail
