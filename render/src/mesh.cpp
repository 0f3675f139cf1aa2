#include "avateer/render/mesh.h"
#include "avateer/data_schema/check.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace avateer::render {

const char* to_string(Primitive p) {
  switch (p) {
    case Primitive::kTriangles: return "triangles";
    case Primitive::kLines: return "lines";
    case Primitive::kPoints: return "points";
  }
  return "unknown";
}

namespace {

int indices_per_primitive(Primitive p) {
  switch (p) {
    case Primitive::kTriangles: return 3;
    case Primitive::kLines: return 2;
    case Primitive::kPoints: return 1;
  }
  return 1;
}

template <class M>
Status check_attribute(const M& m, const char* name, const char* shape, Eigen::Index n, bool optional, const std::string& source) {
  if (optional && m.rows() == 0) return Ok{};
  if (m.rows() != n) {
    return Error(
        ErrorKind::kInvalid, source, name,
        std::string("expected ") + (optional ? "0 or " : "") + std::to_string(n) + " rows (" + shape + "), found " + std::to_string(m.rows()));
  }
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(r, c))) {
        return Error(ErrorKind::kInvalid, source, std::string(name) + "[" + std::to_string(r) + "][" + std::to_string(c) + "]",
                     "expected a finite number, found " + std::to_string(m(r, c)));
      }
    }
  }
  return Ok{};
}

// Joints and weights: both N x 4 or both absent; weights finite and >= 0.
Status check_skin(const VertexJoints& joints, const VertexWeights& weights, Eigen::Index n, const std::string& source) {
  if (joints.rows() == 0 && weights.rows() == 0) return Ok{};
  if (joints.rows() != n) {
    return Error(ErrorKind::kInvalid, source, "joints",
                 "expected " + std::to_string(n) + " rows (N x 4) to go with the " + std::to_string(weights.rows()) +
                     " rows of weights (both or neither), found " + std::to_string(joints.rows()));
  }
  if (weights.rows() != n) {
    return Error(ErrorKind::kInvalid, source, "weights",
                 "expected " + std::to_string(n) + " rows (N x 4) to go with the joints (both or neither), found " + std::to_string(weights.rows()));
  }
  if (Status s = check_attribute(weights, "weights", "N x 4", n, false, source); !s) return s;
  for (Eigen::Index r = 0; r < n; ++r) {
    for (Eigen::Index c = 0; c < 4; ++c) {
      if (weights(r, c) < 0.0f) {
        return Error(ErrorKind::kInvalid, source, "weights[" + std::to_string(r) + "][" + std::to_string(c) + "]",
                     "expected a weight >= 0, found " + std::to_string(weights(r, c)));
      }
    }
  }
  return Ok{};
}

}  // namespace

Status validate_mesh(const MeshData& mesh, const std::string& source) {
  const Eigen::Index n = mesh.positions.rows();
  if (n < 1 || n > kMaxMeshVertices) {
    return Error(ErrorKind::kInvalid, source, "positions",
                 "expected 1 to " + std::to_string(kMaxMeshVertices) + " vertices (N x 3), found " + std::to_string(n));
  }
  if (Status s = check_attribute(mesh.positions, "positions", "N x 3", n, false, source); !s) return s;
  if (Status s = check_attribute(mesh.normals, "normals", "N x 3", n, true, source); !s) return s;
  if (Status s = check_attribute(mesh.uvs, "uvs", "N x 2", n, true, source); !s) return s;
  if (Status s = check_attribute(mesh.colors, "colors", "N x 4", n, true, source); !s) return s;
  if (Status s = check_skin(mesh.joints, mesh.weights, n, source); !s) return s;

  const int per = indices_per_primitive(mesh.primitive);
  const std::size_t count = mesh.indices.empty() ? static_cast<std::size_t>(n) : mesh.indices.size();
  if (count % per != 0) {
    return Error(ErrorKind::kInvalid, source, mesh.indices.empty() ? "positions" : "indices",
                 std::string("expected a multiple of ") + std::to_string(per) + " (" + to_string(mesh.primitive) + "), found " +
                     std::to_string(count) + (mesh.indices.empty() ? " vertices and no indices" : " indices"));
  }
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
    if (mesh.indices[i] >= static_cast<std::uint64_t>(n)) {
      return Error(ErrorKind::kInvalid, source, "indices[" + std::to_string(i) + "]",
                   "expected a vertex index below " + std::to_string(n) + ", found " + std::to_string(mesh.indices[i]));
    }
  }
  return Ok{};
}

VertexNormals compute_vertex_normals(const VertexPositions& positions, const std::vector<std::uint32_t>& indices) {
  const Eigen::Index n = positions.rows();
  AVATEER_CHECK(indices.size() % 3 == 0) << "render::compute_vertex_normals: " << indices.size() << " indices is not a whole number of triangles";
  VertexNormals sum = VertexNormals::Zero(n, 3);
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const std::uint32_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
    AVATEER_CHECK(a < n && b < n && c < n) << "render::compute_vertex_normals: triangle " << t / 3 << " = (" << a << ", " << b << ", " << c
                                           << ") with only " << n << " vertices";
    const Eigen::Vector3f pa = positions.row(a), pb = positions.row(b), pc = positions.row(c);
    const Eigen::RowVector3f area_normal = (pb - pa).cross(pc - pa).transpose();
    sum.row(a) += area_normal;
    sum.row(b) += area_normal;
    sum.row(c) += area_normal;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const float len = sum.row(i).norm();
    if (len > 0.0f && std::isfinite(len)) {
      sum.row(i) /= len;
    } else {
      sum.row(i) << 0.0f, 0.0f, 1.0f;
    }
  }
  return sum;
}

MeshData unit_quad() {
  MeshData q;
  q.positions.resize(4, 3);
  q.positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  q.uvs = q.positions.leftCols<2>();  // v down: the image's top row at y = 0
  q.indices = {0, 1, 2, 0, 2, 3};
  return q;
}

Eigen::Matrix4f quad_to_rect(float x, float y, float width, float height) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m(0, 0) = width;
  m(1, 1) = height;
  m(0, 3) = x;
  m(1, 3) = y;
  return m;
}

}  // namespace avateer::render
