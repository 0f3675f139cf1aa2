// Hand-made meshes for the topology, symmetry and flip tests. Every triangle is counter-clockwise
// seen from outside (template space: +X the viewer's right, +Y up, +Z toward the viewer).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <vector>

namespace avateer::face::testmesh {

struct Mesh {
  Eigen::MatrixX3d vertices;
  Eigen::MatrixX3i triangles;
};

// A flat disc of radius 1 in z = 0, facing +Z: vertex 0 at the centre, then `rings` rings of
// `sectors` vertices each (ring j at radius j / rings, vertex s at angle 2 pi s / sectors).
inline int disc_index(int ring, int s, int sectors) { return 1 + (ring - 1) * sectors + (s % sectors); }
inline Mesh disc(int rings, int sectors) {
  Mesh m;
  m.vertices.resize(1 + rings * sectors, 3);
  m.vertices.row(0).setZero();
  for (int j = 1; j <= rings; ++j) {
    for (int s = 0; s < sectors; ++s) {
      const double a = 2 * std::numbers::pi * s / sectors, r = static_cast<double>(j) / rings;
      m.vertices.row(disc_index(j, s, sectors)) << r * std::cos(a), r * std::sin(a), 0;
    }
  }
  std::vector<Eigen::Vector3i> t;
  for (int s = 0; s < sectors; ++s) t.emplace_back(0, disc_index(1, s, sectors), disc_index(1, s + 1, sectors));
  for (int j = 1; j < rings; ++j) {
    for (int s = 0; s < sectors; ++s) {
      const int a = disc_index(j, s, sectors), b = disc_index(j + 1, s, sectors), c = disc_index(j + 1, s + 1, sectors),
                d = disc_index(j, s + 1, sectors);
      t.emplace_back(a, b, c);
      t.emplace_back(a, c, d);
    }
  }
  m.triangles.resize(static_cast<Eigen::Index>(t.size()), 3);
  for (std::size_t k = 0; k < t.size(); ++k) m.triangles.row(static_cast<Eigen::Index>(k)) = t[k].transpose();
  return m;
}

// A closed UV sphere of radius 1 about the origin, poles on the y axis; triangles wound outward.
inline Mesh uv_sphere(int stacks, int slices) {
  Mesh m;
  const int n = 2 + (stacks - 1) * slices;
  m.vertices.resize(n, 3);
  m.vertices.row(0) << 0, 1, 0;
  m.vertices.row(n - 1) << 0, -1, 0;
  auto at = [&](int i, int j) { return 1 + (i - 1) * slices + (j % slices); };
  for (int i = 1; i < stacks; ++i) {
    const double th = std::numbers::pi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double ph = 2 * std::numbers::pi * j / slices;
      m.vertices.row(at(i, j)) << std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph);
    }
  }
  std::vector<Eigen::Vector3i> t;
  for (int j = 0; j < slices; ++j) {
    t.emplace_back(0, at(1, j), at(1, j + 1));
    t.emplace_back(n - 1, at(stacks - 1, j + 1), at(stacks - 1, j));
  }
  for (int i = 1; i < stacks - 1; ++i) {
    for (int j = 0; j < slices; ++j) {
      t.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      t.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  m.triangles.resize(static_cast<Eigen::Index>(t.size()), 3);
  for (std::size_t k = 0; k < t.size(); ++k) {
    Eigen::Vector3i tri = t[k];
    const Eigen::Vector3d a = m.vertices.row(tri[0]), b = m.vertices.row(tri[1]), c = m.vertices.row(tri[2]);
    if ((b - a).cross(c - a).dot(a + b + c) < 0) std::swap(tri[1], tri[2]);  // wind outward
    m.triangles.row(static_cast<Eigen::Index>(k)) = tri.transpose();
  }
  return m;
}

// A bumpy face-like sheet symmetric about x = 0: columns x_k = (k - K) / K for k = 0..2K (so
// mirrored columns have exactly opposite x), rows y_r = r / R + 0.3 (r / R)^2 (not symmetric in y),
// z an even function of x. Vertex (k, r) mirrors (2K - k, r). With `mirrored_triangulation`, the
// cells left of x = 0 are split along one diagonal and those right of it along the other (the
// triangulation mirrors too); otherwise every cell is split the same way (it does not).
struct Grid {
  Mesh mesh;
  int half_columns = 0;                   // K
  int rows = 0;                           // R + 1 rows, r = 0..R
  std::vector<int> index_of;              // (k, r) -> vertex
  std::vector<std::optional<int>> truth;  // the true mirror map
  int at(int k, int r) const { return index_of[static_cast<std::size_t>(r * (2 * half_columns + 1) + k)]; }
};

inline double grid_z(double x, double y) { return 0.3 * std::exp(-4 * (x * x + (y - 0.4) * (y - 0.4))) + 0.2 * x * x - 0.15 * y * x * x; }

// `seed` != 0 shuffles the vertex order (so the map is not index arithmetic).
inline Grid symmetric_grid(int half_columns, int r_max, bool mirrored_triangulation, unsigned seed = 0) {
  Grid g;
  g.half_columns = half_columns;
  g.rows = r_max + 1;
  const int cols = 2 * half_columns + 1, n = cols * g.rows;
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  if (seed != 0) {
    std::mt19937 rng(seed);
    std::shuffle(order.begin(), order.end(), rng);
  }
  g.index_of = order;
  g.mesh.vertices.resize(n, 3);
  for (int r = 0; r < g.rows; ++r) {
    for (int k = 0; k < cols; ++k) {
      const double x = static_cast<double>(k - half_columns) / half_columns;
      const double y = static_cast<double>(r) / r_max + 0.3 * (static_cast<double>(r) / r_max) * (static_cast<double>(r) / r_max);
      g.mesh.vertices.row(g.at(k, r)) << x, y, grid_z(x, y);
    }
  }
  std::vector<Eigen::Vector3i> t;
  for (int r = 0; r < r_max; ++r) {
    for (int k = 0; k < cols - 1; ++k) {
      const int a = g.at(k, r), b = g.at(k + 1, r), c = g.at(k + 1, r + 1), d = g.at(k, r + 1);  // CCW from +Z
      const bool slash = !mirrored_triangulation || k < half_columns;
      if (slash) {  // diagonal a-c
        t.emplace_back(a, b, c);
        t.emplace_back(a, c, d);
      } else {  // diagonal b-d
        t.emplace_back(a, b, d);
        t.emplace_back(b, c, d);
      }
    }
  }
  g.mesh.triangles.resize(static_cast<Eigen::Index>(t.size()), 3);
  for (std::size_t k = 0; k < t.size(); ++k) g.mesh.triangles.row(static_cast<Eigen::Index>(k)) = t[k].transpose();
  g.truth.resize(static_cast<std::size_t>(n));
  for (int r = 0; r < g.rows; ++r) {
    for (int k = 0; k < cols; ++k) g.truth[static_cast<std::size_t>(g.at(k, r))] = g.at(cols - 1 - k, r);
  }
  return g;
}

// A random rotation (axis and angle) from `rng`.
inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  return Eigen::AngleAxisd(u(rng), Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized()).toRotationMatrix();
}

}  // namespace avateer::face::testmesh
