#include "hierarchy.h"

namespace avateer::gltf::detail {

Result<Forest> build_forest(const std::vector<Node>& nodes, const std::string& source) {
  const std::size_t n = nodes.size();
  Forest f;
  f.parent.assign(n, std::nullopt);
  std::vector<std::vector<std::size_t>> kids(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& children = nodes[i].children;
    for (std::size_t k = 0; k < children.size(); ++k) {
      const std::size_t c = children[k];
      const std::string field = at(at("nodes", i) + ".children", k);
      if (c >= n) {
        return Error(ErrorKind::kInvalid, source, field, "node index " + std::to_string(c) + " is out of range (" + std::to_string(n) + " nodes)");
      }
      if (c == i) return Error(ErrorKind::kInvalid, source, field, "a node cannot be its own child");
      if (f.parent[c]) {
        return Error(
            ErrorKind::kInvalid, source, field,
            "nodes[" + std::to_string(c) + "] is already a child of nodes[" + std::to_string(*f.parent[c]) + "]; a node has at most one parent");
      }
      f.parent[c] = i;
      kids[i].push_back(c);
    }
  }
  // Breadth-first from the roots. With at most one parent per node, the nodes not reached are
  // exactly those on (or below) a cycle.
  f.order.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.parent[i]) f.order.push_back(i);
  }
  for (std::size_t head = 0; head < f.order.size(); ++head) {
    for (std::size_t c : kids[f.order[head]]) f.order.push_back(c);
  }
  if (f.order.size() != n) {
    std::vector<bool> seen(n, false);
    for (std::size_t i : f.order) seen[i] = true;
    std::size_t first = 0;
    while (first < n && seen[first]) ++first;
    return Error(ErrorKind::kInvalid, source, at("nodes", first) + ".children",
                 "the node hierarchy has a cycle through nodes[" + std::to_string(first) + "]");
  }
  return f;
}

}  // namespace avateer::gltf::detail
