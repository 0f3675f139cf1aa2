// A static 3-D k-d tree over a point set: nearest neighbour and radius queries (private to
// blendshapes; nanoflann is not a dependency, and OpenCV's flann is not linked here).
//
// Ties are broken by the smaller point index, so every query is deterministic. Tested directly in
// tests/blendshapes/symmetry_test.cpp against brute force.
//
//   SymmetryPointTree tree(vertices);                  // N x 3, copied
//   auto [index, squared] = tree.nearest(q);           // requires N >= 1
//   std::vector<PointHit> hits = tree.within(q, r);    // every point with |p - q| <= r, nearest first
//
// Thread safety: const queries are safe concurrently.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace avateer::face::detail {

struct PointHit {
  int index = 0;
  double squared_distance = 0;
};

class SymmetryPointTree {
 public:
  explicit SymmetryPointTree(const Eigen::MatrixX3d& points);

  int size() const { return static_cast<int>(points_.rows()); }

  // The nearest point (smallest squared distance, then smallest index). Requires size() >= 1.
  PointHit nearest(const Eigen::Vector3d& query) const;

  // Every point within `radius` (inclusive), sorted by squared distance, then index.
  std::vector<PointHit> within(const Eigen::Vector3d& query, double radius) const;

 private:
  struct Node {
    int begin = 0, end = 0;   // range in order_
    int axis = 0;             // split axis (internal nodes)
    double split = 0;         // order_[begin, mid) have coordinate <= split, [mid, end) >= split
    int left = 0, right = 0;  // child nodes (internal nodes)
    bool leaf = true;
  };
  int build(int begin, int end);
  void nearest_in(int node, const Eigen::Vector3d& q, PointHit& best) const;
  void within_in(int node, const Eigen::Vector3d& q, double r2, std::vector<PointHit>& out) const;

  Eigen::MatrixX3d points_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace avateer::face::detail
