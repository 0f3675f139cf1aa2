// avateer/avatar_runtime/pose.h — a skeleton's joints placed in the world: the output of forward
// kinematics, and the input that retargeting and skinning will take.
//
// A `Pose` is indexed like the skeleton it was computed from (for a BVH file, like
// BvhMotion::joints). It holds global (world-space) values only; local transforms stay with their
// source. Conventions (DESIGN.md): right-handed, +Y up, metres once the source's units are
// converted. A rotation's COLUMNS are the joint's local X, Y and Z axes expressed in world
// coordinates, so `positions[j] + rotations[j] * v` maps a point v given in joint j's frame to the
// world.
//
//   Pose p = pose_at(motion, 0);
//   Eigen::Vector3d head = p.positions[*motion.find_joint("Head")];
//
// Thread safety: a plain value.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace avateer::avatar {

struct Pose {
  std::vector<Eigen::Vector3d> positions;  // joint_count, world position of each joint's origin (metres)
  std::vector<Eigen::Matrix3d> rotations;  // joint_count, world orientation (orthonormal, det +1)

  int joint_count() const { return static_cast<int>(positions.size()); }
  bool operator==(const Pose&) const = default;
};

}  // namespace avateer::avatar
