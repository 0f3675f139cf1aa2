// avateer/blendshapes/vertex_selection.h — which of a face's N landmarks a solver uses, from an
// optional list of vertices and an optional visibility mask (expression_weights.h, and the
// tracker's head_pose.h, take both in their options).
//
//   auto used = select_vertices(1386, options.vertices, options.visible, "head pose");
//   // vertices empty: every i with visible[i] (visible empty: all); else the listed ones that are
//   // visible, in the listed order
//
// Failure (kInvalid, source `source`): visible neither empty nor N long ("options.visible"); a
// listed vertex out of range or listed twice ("options.vertices[k]"). An empty result is not an
// error here (each solver says how many points it needs). Pure; nothing is printed.
#pragma once

#include <string>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::face {

Result<std::vector<int>> select_vertices(int n, const std::vector<int>& vertices, const std::vector<bool>& visible, const std::string& source);

}  // namespace avateer::face
