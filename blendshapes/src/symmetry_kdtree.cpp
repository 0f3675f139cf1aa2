#include "symmetry_kdtree.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace avateer::face::detail {
namespace {

constexpr int kLeafSize = 8;

bool better(double d2, int index, const PointHit& best) { return d2 < best.squared_distance || (d2 == best.squared_distance && index < best.index); }

}  // namespace

SymmetryPointTree::SymmetryPointTree(const Eigen::MatrixX3d& points) : points_(points) {
  order_.resize(static_cast<std::size_t>(points_.rows()));
  std::iota(order_.begin(), order_.end(), 0);
  if (!order_.empty()) {
    nodes_.reserve(2 * order_.size() / kLeafSize + 2);
    build(0, static_cast<int>(order_.size()));
  }
}

int SymmetryPointTree::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{begin, end});
  if (end - begin <= kLeafSize) return id;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int k = begin; k < end; ++k) {
    const Eigen::Vector3d p = points_.row(order_[static_cast<std::size_t>(k)]).transpose();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  if (hi[axis] == lo[axis]) return id;  // all points coincide: one leaf
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return points_(a, axis) < points_(b, axis); });
  const double split = points_(order_[static_cast<std::size_t>(mid)], axis);
  const int left = build(begin, mid);
  const int right = build(mid, end);
  Node& node = nodes_[static_cast<std::size_t>(id)];
  node.leaf = false;
  node.axis = axis;
  node.split = split;
  node.left = left;
  node.right = right;
  return id;
}

PointHit SymmetryPointTree::nearest(const Eigen::Vector3d& query) const {
  PointHit best{std::numeric_limits<int>::max(), std::numeric_limits<double>::infinity()};
  if (!nodes_.empty()) nearest_in(0, query, best);
  return best;
}

void SymmetryPointTree::nearest_in(int id, const Eigen::Vector3d& q, PointHit& best) const {
  const Node& node = nodes_[static_cast<std::size_t>(id)];
  if (node.leaf) {
    for (int k = node.begin; k < node.end; ++k) {
      const int i = order_[static_cast<std::size_t>(k)];
      const double d2 = (points_.row(i).transpose() - q).squaredNorm();
      if (better(d2, i, best)) best = PointHit{i, d2};
    }
    return;
  }
  const double diff = q[node.axis] - node.split;
  const int first = diff <= 0 ? node.left : node.right;
  const int second = diff <= 0 ? node.right : node.left;
  nearest_in(first, q, best);
  // <=: a point at exactly the best distance with a smaller index may lie on the far side.
  if (diff * diff <= best.squared_distance) nearest_in(second, q, best);
}

std::vector<PointHit> SymmetryPointTree::within(const Eigen::Vector3d& query, double radius) const {
  std::vector<PointHit> out;
  if (nodes_.empty() || !(radius >= 0)) return out;
  within_in(0, query, radius * radius, out);
  std::sort(out.begin(), out.end(), [](const PointHit& a, const PointHit& b) {
    return a.squared_distance < b.squared_distance || (a.squared_distance == b.squared_distance && a.index < b.index);
  });
  return out;
}

void SymmetryPointTree::within_in(int id, const Eigen::Vector3d& q, double r2, std::vector<PointHit>& out) const {
  const Node& node = nodes_[static_cast<std::size_t>(id)];
  if (node.leaf) {
    for (int k = node.begin; k < node.end; ++k) {
      const int i = order_[static_cast<std::size_t>(k)];
      const double d2 = (points_.row(i).transpose() - q).squaredNorm();
      if (d2 <= r2) out.push_back(PointHit{i, d2});
    }
    return;
  }
  const double diff = q[node.axis] - node.split;
  if (diff <= 0 || diff * diff <= r2) within_in(node.left, q, r2, out);
  if (diff >= 0 || diff * diff <= r2) within_in(node.right, q, r2, out);
}

}  // namespace avateer::face::detail
