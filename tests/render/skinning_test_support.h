// Helpers shared by the skinning tests: a generated skinned mesh, random rigid bones, and the CPU
// reference of linear-blend skinning (program.h), computed in double as sum_k w_k * (B_k * (p, 1)).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "avateer/render/mesh.h"

namespace avateer::render::testing {

inline Eigen::Matrix4f translation(float x, float y, float z) {
  Eigen::Matrix4f t = Eigen::Matrix4f::Identity();
  t.topRightCorner<3, 1>() = Eigen::Vector3f(x, y, z);
  return t;
}

// A rotation about a random axis by a random angle, then a translation in [-1, 1]^3.
inline Eigen::Matrix4f random_rigid(std::mt19937& rng) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  const Eigen::Quaternionf q = Eigen::Quaternionf(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = q.toRotationMatrix();
  m.topRightCorner<3, 1>() = Eigen::Vector3f(uniform(rng), uniform(rng), uniform(rng));
  return m;
}

inline std::vector<Eigen::Matrix4f> random_rigid_bones(std::size_t n, std::mt19937& rng) {
  std::vector<Eigen::Matrix4f> bones;
  for (std::size_t i = 0; i < n; ++i) bones.push_back(random_rigid(rng));
  return bones;
}

// A (cells + 1)^2-vertex grid over [-1, 1]^2 with a little random relief in z, two CCW triangles
// per cell, vertex normals, uvs, and a random skin: 1 to 4 distinct joints in [0, joints) per vertex
// with random weights normalised to sum to 1 (the unused slots joint 0, weight 0, as glTF writes).
inline MeshData skinned_grid(int cells, int joints, std::mt19937& rng) {
  const int side = cells + 1;
  const int n = side * side;
  std::uniform_real_distribution<float> relief(-0.1f, 0.1f);
  std::uniform_real_distribution<float> unit(0.05f, 1.0f);
  std::uniform_int_distribution<int> influences(1, std::min(4, joints));
  std::uniform_int_distribution<int> joint(0, joints - 1);
  MeshData m;
  m.positions.resize(n, 3);
  m.uvs.resize(n, 2);
  m.joints = VertexJoints::Zero(n, 4);
  m.weights = VertexWeights::Zero(n, 4);
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      const int i = y * side + x;
      const float u = static_cast<float>(x) / cells, v = static_cast<float>(y) / cells;
      m.positions.row(i) << -1.0f + 2.0f * u, -1.0f + 2.0f * v, relief(rng);
      m.uvs.row(i) << u, 1.0f - v;
      const int k_used = influences(rng);
      std::vector<int> chosen;
      while (static_cast<int>(chosen.size()) < k_used) {
        const int j = joint(rng);
        if (std::find(chosen.begin(), chosen.end(), j) == chosen.end()) chosen.push_back(j);
      }
      float sum = 0.0f;
      for (int k = 0; k < k_used; ++k) {
        m.joints(i, k) = static_cast<std::uint16_t>(chosen[k]);
        m.weights(i, k) = unit(rng);
        sum += m.weights(i, k);
      }
      m.weights.row(i) /= sum;
    }
  }
  for (int y = 0; y < cells; ++y) {
    for (int x = 0; x < cells; ++x) {
      const std::uint32_t a = y * side + x, b = a + 1, c = a + side + 1, d = a + side;
      m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
  }
  m.normals = compute_vertex_normals(m.positions, m.indices);
  return m;
}

// The CPU reference of the skinned positions, in double: sum_k w_k * (B[j_k] * (p, 1)).xyz.
inline VertexPositions skin_reference(const MeshData& m, const std::vector<Eigen::Matrix4f>& bones) {
  VertexPositions out(m.positions.rows(), 3);
  for (Eigen::Index i = 0; i < m.positions.rows(); ++i) {
    const Eigen::Vector4d p(m.positions(i, 0), m.positions(i, 1), m.positions(i, 2), 1.0);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      sum += static_cast<double>(m.weights(i, k)) * (bones[m.joints(i, k)].cast<double>() * p).head<3>();
    }
    out.row(i) = sum.cast<float>().transpose();
  }
  return out;
}

// The CPU reference of the skinned normals: normalize(sum_k w_k * linear(B[j_k]) * n), in double.
inline VertexNormals skin_normals_reference(const MeshData& m, const std::vector<Eigen::Matrix4f>& bones) {
  VertexNormals out(m.normals.rows(), 3);
  for (Eigen::Index i = 0; i < m.normals.rows(); ++i) {
    const Eigen::Vector3d n = m.normals.row(i).transpose().cast<double>();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      sum += static_cast<double>(m.weights(i, k)) * (bones[m.joints(i, k)].topLeftCorner<3, 3>().cast<double>() * n);
    }
    out.row(i) = sum.normalized().cast<float>().transpose();
  }
  return out;
}

// The largest |a - b| over all coordinates.
inline float max_abs_diff(const VertexPositions& a, const VertexPositions& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace avateer::render::testing
