// The CPU reference of linear blend skinning (skinning.h): morphs first, then
// v' = sum_i w_i (M_i v), accumulated in float from i = 0 to 3.
#include <cstdio>
#include <cstdlib>

#include "avateer/avatar_runtime/skinning.h"
#include "avateer/data_schema/check.h"

namespace avateer::avatar {
namespace {

template <bool kNormals>
void skin(const SkinnedPart& part, std::span<const Eigen::Matrix4f> m, std::span<const float> morph, std::span<float> out) {
  const Eigen::Index n = part.positions.rows();
  const gltf::Vectors3& base = kNormals ? part.normals : part.positions;
  const std::vector<gltf::Vectors3>& deltas = kNormals ? part.target_normal_deltas : part.target_deltas;
  AVATEER_CHECK(static_cast<long>(out.size()) == 3 * static_cast<long>(n))
      << "avateer skinning: output size is not 3N (" << out.size() << " vs " << 3 * n << ")";
  AVATEER_CHECK(morph.empty() || morph.size() == part.target_deltas.size())
      << "avateer skinning: morph weight count differs from the target count (" << morph.size() << " vs " << part.target_deltas.size() << ")";
  AVATEER_CHECK(base.rows() == n && part.weights.rows() == n && part.joints.rows() == n)
      << "avateer skinning: part attributes differ in rows (" << base.rows() << " vs " << n << ")";
  const std::size_t k_count = deltas.empty() ? 0 : morph.size();
  const auto joints = static_cast<long>(m.size());
  for (Eigen::Index v = 0; v < n; ++v) {
    Eigen::Vector3f p = base.row(v).transpose();
    for (std::size_t k = 0; k < k_count; ++k) {
      if (morph[k] != 0.0f) p += morph[k] * deltas[k].row(v).transpose();
    }
    Eigen::Vector3f acc = Eigen::Vector3f::Zero();
    for (int i = 0; i < 4; ++i) {
      const float w = part.weights(v, i);
      if (w == 0.0f) continue;
      const long j = part.joints(v, i);
      AVATEER_CHECK(j < joints) << "avateer skinning: joint index beyond the joint matrices (" << j << " vs " << joints << ")";
      const Eigen::Matrix4f& mj = m[static_cast<std::size_t>(j)];
      if constexpr (kNormals) {
        acc += w * (mj.topLeftCorner<3, 3>() * p);
      } else {
        acc += w * (mj.topLeftCorner<3, 3>() * p + mj.topRightCorner<3, 1>());
      }
    }
    if constexpr (kNormals) {
      const float len = acc.norm();
      if (len > 0.0f) acc /= len;
    }
    out[static_cast<std::size_t>(3 * v)] = acc.x();
    out[static_cast<std::size_t>(3 * v + 1)] = acc.y();
    out[static_cast<std::size_t>(3 * v + 2)] = acc.z();
  }
}

}  // namespace

void skin_positions(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights,
                    std::span<float> out) {
  skin<false>(part, joint_matrices, morph_weights, out);
}

void skin_normals(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights,
                  std::span<float> out) {
  skin<true>(part, joint_matrices, morph_weights, out);
}

gltf::Vectors3 skin_positions(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights) {
  gltf::Vectors3 out(part.positions.rows(), 3);
  skin_positions(part, joint_matrices, morph_weights, std::span<float>(out.data(), static_cast<std::size_t>(out.size())));
  return out;
}

gltf::Vectors3 skin_normals(const SkinnedPart& part, std::span<const Eigen::Matrix4f> joint_matrices, std::span<const float> morph_weights) {
  gltf::Vectors3 out(part.positions.rows(), 3);
  skin_normals(part, joint_matrices, morph_weights, std::span<float>(out.data(), static_cast<std::size_t>(out.size())));
  return out;
}

}  // namespace avateer::avatar
