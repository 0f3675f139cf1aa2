// select_vertices (vertex_selection.h).
#include "avateer/blendshapes/vertex_selection.h"

namespace avateer::face {

Result<std::vector<int>> select_vertices(int n, const std::vector<int>& vertices, const std::vector<bool>& visible, const std::string& source) {
  auto invalid = [&](const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, source, field, what); };
  if (!visible.empty() && static_cast<int>(visible.size()) != n) {
    return invalid("options.visible", "expected empty or " + std::to_string(n) + " entries, found " + std::to_string(visible.size()));
  }
  std::vector<int> out;
  if (vertices.empty()) {
    out.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      if (visible.empty() || visible[static_cast<std::size_t>(i)]) out.push_back(i);
    }
    return out;
  }
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    const int v = vertices[k];
    const std::string field = "options.vertices[" + std::to_string(k) + "]";
    if (v < 0 || v >= n) return invalid(field, "vertex " + std::to_string(v) + " out of range 0.." + std::to_string(n - 1));
    if (seen[static_cast<std::size_t>(v)]) return invalid(field, "vertex " + std::to_string(v) + " listed twice");
    seen[static_cast<std::size_t>(v)] = true;
    if (visible.empty() || visible[static_cast<std::size_t>(v)]) out.push_back(v);
  }
  return out;
}

}  // namespace avateer::face
