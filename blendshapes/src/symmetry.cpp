// compute_symmetry: an ICP for reflections, then mutual, topology-checked vertex pairing.
// The steps and constants are described in symmetry.h.
#include "avateer/blendshapes/symmetry.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "avateer/blendshapes/topology.h"
#include "symmetry_kdtree.h"

namespace avateer::face {
namespace {

constexpr const char* kSource = "symmetry";
constexpr double kNearlyEqualVariance = 0.05;  // principal variances this close: their axes are arbitrary
constexpr int kCircleSamples = 18;             // every 10 degrees over a half circle
constexpr int kSphereSamples = 64;             // over a half sphere
constexpr double kFlatExtent = 1e-6;           // of the bounding box diagonal
constexpr int kMaxIcpSteps = 100;
constexpr double kIcpConverged = 1e-13;  // normal change + offset change / diagonal
constexpr double kTrimFactor = 2.5;      // ICP keeps matches within 2.5 x the median distance
constexpr double kTieFraction = 0.01;    // of the tolerance: candidates this close are equally near
constexpr double kQuorum = 0.5;          // "most neighbours": more than half
constexpr int kMaxPairingRounds = 5;
constexpr double kRmsTie = 1e-5;  // of the width: RMS differences below this are float noise

using detail::PointHit;
using detail::SymmetryPointTree;

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  double d = 0;
};

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, kSource, field, what); }

Eigen::Vector3d point(const Eigen::MatrixX3d& v, int i) { return v.row(i).transpose(); }

Eigen::Vector3d reflect(const Plane& pl, const Eigen::Vector3d& p) { return p - 2 * (pl.n.dot(p) - pl.d) * pl.n; }

double extent_along(const Eigen::MatrixX3d& v, const Eigen::Vector3d& n) {
  const Eigen::VectorXd s = v * n;
  return s.maxCoeff() - s.minCoeff();
}

// Least-squares reflection mapping p_i to q_j for pairs (i, j), both ways round (symmetry.h).
// nullopt when the pairs hold no evidence of a reflection (e.g. only midline self-pairs).
std::optional<Plane> fit_plane(const Eigen::MatrixX3d& v, const std::vector<std::pair<int, int>>& pairs) {
  if (pairs.empty()) return std::nullopt;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& [i, j] : pairs) m += point(v, i) + point(v, j);
  m /= 2.0 * static_cast<double>(pairs.size());
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  for (const auto& [i, j] : pairs) {
    const Eigen::Vector3d p = point(v, i) - m, q = point(v, j) - m;
    cross += p * q.transpose() + q * p.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cross);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(0) < 0)) return std::nullopt;
  Plane pl;
  pl.n = eig.eigenvectors().col(0).normalized();
  pl.d = pl.n.dot(m);
  return pl;
}

// Same plane, the normal turned to agree with `reference`.
Plane aligned(Plane pl, const Eigen::Vector3d& reference) {
  if (pl.n.dot(reference) < 0) {
    pl.n = -pl.n;
    pl.d = -pl.d;
  }
  return pl;
}

struct Candidate {
  Plane plane;
  int matched = 0;  // vertices whose reflection lands within the tolerance of a vertex
  double rms = 0;   // of those distances, over the face width
};

Candidate run_icp(const Eigen::MatrixX3d& v, const SymmetryPointTree& tree, Plane pl, double tolerance, double diagonal) {
  const int n = static_cast<int>(v.rows());
  std::vector<double> dist(static_cast<std::size_t>(n));
  std::vector<int> nearest(static_cast<std::size_t>(n));
  auto match_all = [&](const Plane& p) {
    for (int i = 0; i < n; ++i) {
      const PointHit h = tree.nearest(reflect(p, point(v, i)));
      nearest[static_cast<std::size_t>(i)] = h.index;
      dist[static_cast<std::size_t>(i)] = std::sqrt(h.squared_distance);
    }
  };
  for (int step = 0; step < kMaxIcpSteps; ++step) {
    match_all(pl);
    std::vector<double> sorted = dist;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double keep = std::max(kTrimFactor * sorted[static_cast<std::size_t>(n / 2)], tolerance * extent_along(v, pl.n));
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < n; ++i) {
      if (dist[static_cast<std::size_t>(i)] <= keep) pairs.emplace_back(i, nearest[static_cast<std::size_t>(i)]);
    }
    const std::optional<Plane> fitted = fit_plane(v, pairs);
    if (!fitted) break;
    const Plane next = aligned(*fitted, pl.n);
    const double moved = (next.n - pl.n).norm() + std::abs(next.d - pl.d) / diagonal;
    pl = next;
    if (moved <= kIcpConverged) break;
  }
  match_all(pl);
  Candidate c{pl};
  const double width = extent_along(v, pl.n);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double e = dist[static_cast<std::size_t>(i)];
    if (e <= tolerance * width) {
      ++c.matched;
      sum += (e / width) * (e / width);
    }
  }
  c.rms = c.matched > 0 ? std::sqrt(sum / c.matched) : 0;
  return c;
}

bool better_candidate(const Candidate& a, const Candidate& b) {
  if (a.matched != b.matched) return a.matched > b.matched;
  if (std::abs(a.rms - b.rms) > kRmsTie) return a.rms < b.rms;
  return std::abs(a.plane.n.x()) > std::abs(b.plane.n.x());
}

std::vector<Eigen::Vector3d> initial_normals(const Eigen::MatrixX3d& v) {
  const Eigen::RowVector3d mean = v.colwise().mean();
  const Eigen::MatrixX3d centred = v.rowwise() - mean;
  const Eigen::Matrix3d cov = centred.transpose() * centred / static_cast<double>(v.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues();
  const Eigen::Matrix3d axes = eig.eigenvectors();
  std::vector<Eigen::Vector3d> out = {Eigen::Vector3d::UnitX(), axes.col(0), axes.col(1), axes.col(2)};
  auto close = [&](int a, int b) { return std::abs(lambda(a) - lambda(b)) <= kNearlyEqualVariance * std::max(lambda(a), lambda(b)); };
  if (close(0, 1) && close(1, 2)) {
    const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
    for (int k = 0; k < kSphereSamples; ++k) {
      const double z = 1 - (k + 0.5) / kSphereSamples, r = std::sqrt(1 - z * z), phi = golden * k;
      out.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
  } else {
    for (int a = 0; a < 3; ++a) {
      for (int b = a + 1; b < 3; ++b) {
        if (!close(a, b)) continue;
        for (int k = 1; k < kCircleSamples; ++k) {
          const double t = std::numbers::pi * k / kCircleSamples;
          out.push_back(std::cos(t) * axes.col(a) + std::sin(t) * axes.col(b));
        }
      }
    }
  }
  std::vector<Eigen::Vector3d> unique;
  for (const Eigen::Vector3d& d : out) {
    const Eigen::Vector3d u = d.normalized();
    if (std::none_of(unique.begin(), unique.end(), [&](const Eigen::Vector3d& w) { return std::abs(w.dot(u)) > 1 - 1e-12; })) {
      unique.push_back(u);
    }
  }
  return unique;
}

bool contains(const std::vector<int>& sorted, int x) { return std::binary_search(sorted.begin(), sorted.end(), x); }

// One pairing pass against a fixed plane (steps 3-4 of symmetry.h).
std::vector<std::optional<int>> pair_vertices(const Eigen::MatrixX3d& v, const SymmetryPointTree& tree, const std::vector<std::vector<int>>& adj,
                                              const Plane& pl, const SymmetryOptions& options) {
  const int n = static_cast<int>(v.rows());
  const double tolerance = options.match_tolerance * extent_along(v, pl.n);
  const double tie = kTieFraction * tolerance;
  std::vector<std::vector<PointHit>> candidates(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) candidates[static_cast<std::size_t>(i)] = tree.within(reflect(pl, point(v, i)), tolerance);

  // How many neighbours of i have a candidate among the neighbours of j.
  auto ring_score = [&](int i, int j) {
    int count = 0;
    for (int a : adj[static_cast<std::size_t>(i)]) {
      const auto& ca = candidates[static_cast<std::size_t>(a)];
      if (std::any_of(ca.begin(), ca.end(), [&](const PointHit& h) { return contains(adj[static_cast<std::size_t>(j)], h.index); })) {
        ++count;
      }
    }
    return count;
  };
  auto quorum = [&](int count, std::size_t of) { return count > kQuorum * static_cast<double>(of); };

  std::vector<std::optional<int>> choice(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto& ci = candidates[static_cast<std::size_t>(i)];
    if (ci.empty()) continue;
    const std::size_t ring = adj[static_cast<std::size_t>(i)].size();
    if (!options.check_topology || ring == 0) {
      choice[static_cast<std::size_t>(i)] = ci.front().index;
      continue;
    }
    std::optional<int> best;
    int best_score = -1;
    double nearest = 0;
    for (const PointHit& h : ci) {  // nearest first
      const int score = ring_score(i, h.index);
      if (!quorum(score, ring)) continue;
      const double d = std::sqrt(h.squared_distance);
      if (!best) nearest = d;
      if (d > nearest + tie) break;
      if (score > best_score) {
        best = h.index;
        best_score = score;
      }
    }
    choice[static_cast<std::size_t>(i)] = best;
  }

  std::vector<std::optional<int>> map(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto& c = choice[static_cast<std::size_t>(i)];
    if (c && choice[static_cast<std::size_t>(*c)] == i) map[static_cast<std::size_t>(i)] = c;
  }
  if (!options.check_topology) return map;

  // The mirrored one-ring of i must land on the one-ring of j, both ways round.
  auto ring_maps = [&](int i, int j) {
    const auto& ring = adj[static_cast<std::size_t>(i)];
    int count = 0;
    for (int a : ring) {
      const auto& ma = map[static_cast<std::size_t>(a)];
      if (ma && contains(adj[static_cast<std::size_t>(j)], *ma)) ++count;
    }
    return ring.empty() ? adj[static_cast<std::size_t>(j)].empty() : quorum(count, ring.size());
  };
  std::vector<std::optional<int>> accepted = map;
  for (int i = 0; i < n; ++i) {
    const auto& j = map[static_cast<std::size_t>(i)];
    if (j && !(ring_maps(i, *j) && ring_maps(*j, i))) {
      accepted[static_cast<std::size_t>(i)].reset();
      accepted[static_cast<std::size_t>(*j)].reset();
    }
  }
  return accepted;
}

std::vector<std::pair<int, int>> pairs_of(const std::vector<std::optional<int>>& map) {
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map[i]) pairs.emplace_back(static_cast<int>(i), *map[i]);
  }
  return pairs;
}

Status validate_input(const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& t, const SymmetryOptions& options) {
  if (v.rows() < 2) return invalid("vertices", "expected at least 2 vertices, found " + std::to_string(v.rows()));
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    if (!v.row(i).allFinite()) return invalid("vertices[" + std::to_string(i) + "]", "non-finite coordinate");
  }
  for (Eigen::Index k = 0; k < t.rows(); ++k) {
    for (int c = 0; c < 3; ++c) {
      if (t(k, c) < 0 || t(k, c) >= v.rows()) {
        return invalid("triangles[" + std::to_string(k) + "]",
                       "vertex index " + std::to_string(t(k, c)) + " outside 0.." + std::to_string(v.rows() - 1));
      }
    }
  }
  if (!(options.match_tolerance > 0 && options.match_tolerance <= 1)) {
    return invalid("options.match_tolerance", "expected a fraction in (0, 1], found " + std::to_string(options.match_tolerance));
  }
  return Ok{};
}

}  // namespace

Result<SymmetryResult> compute_symmetry(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles, const SymmetryOptions& options) {
  if (Status s = validate_input(vertices, triangles, options); !s) return s.error();
  const int n = static_cast<int>(vertices.rows());
  const double diagonal = (vertices.colwise().maxCoeff() - vertices.colwise().minCoeff()).norm();
  if (!(diagonal > 0)) return invalid("vertices", "all " + std::to_string(n) + " vertices coincide: no mirror plane");

  const SymmetryPointTree tree(vertices);
  const Eigen::Vector3d centroid = vertices.colwise().mean().transpose();
  std::optional<Candidate> best;
  for (const Eigen::Vector3d& normal : initial_normals(vertices)) {
    if (extent_along(vertices, normal) < kFlatExtent * diagonal) continue;
    const Candidate c = run_icp(vertices, tree, Plane{normal, normal.dot(centroid)}, options.match_tolerance, diagonal);
    if (extent_along(vertices, c.plane.n) < kFlatExtent * diagonal) continue;
    if (!best || better_candidate(c, *best)) best = c;
  }
  if (!best) return invalid("vertices", "the " + std::to_string(n) + " vertices are flat in every direction: no mirror plane");

  const std::vector<std::vector<int>> adj = vertex_adjacency(n, triangles);
  Plane plane = best->plane;
  std::vector<std::optional<int>> map;
  for (int round = 0; round < kMaxPairingRounds; ++round) {
    std::vector<std::optional<int>> next = pair_vertices(vertices, tree, adj, plane, options);
    const bool stable = next == map;
    map = std::move(next);
    if (const std::optional<Plane> fitted = fit_plane(vertices, pairs_of(map))) plane = aligned(*fitted, plane.n);
    if (stable) break;
  }

  // Canonical sign: the largest-magnitude component of the normal positive.
  int axis = 0;
  plane.n.cwiseAbs().maxCoeff(&axis);
  plane = aligned(plane, Eigen::Vector3d::Unit(axis));

  SymmetryResult out;
  out.plane_normal = plane.n;
  out.plane_offset = plane.d;
  out.map = std::move(map);
  const double width = extent_along(vertices, plane.n);
  double sum = 0;
  int paired = 0;
  for (int i = 0; i < n; ++i) {
    const auto& j = out.map[static_cast<std::size_t>(i)];
    if (!j) {
      out.unmatched.push_back(i);
      continue;
    }
    ++paired;
    sum += (reflect(plane, point(vertices, i)) - point(vertices, *j)).squaredNorm();
  }
  out.paired_ratio = static_cast<double>(paired) / n;
  out.residual = paired > 0 && width > 0 ? std::sqrt(sum / paired) / width : 0;
  return out;
}

}  // namespace avateer::face
