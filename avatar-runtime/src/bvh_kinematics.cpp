#include "avateer/avatar_runtime/bvh_kinematics.h"
#include "avateer/data_schema/check.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>

namespace avateer::avatar {
namespace {

void check_row(const char* function, const BvhMotion& motion, std::span<const double> row) {
  AVATEER_CHECK(row.size() == static_cast<std::size_t>(motion.channel_count))
      << "avateer::avatar::" << function << ": row has " << row.size() << " values, the motion has " << motion.channel_count << " channels";
}

void check_joint(const char* function, const BvhMotion& motion, int joint) {
  AVATEER_CHECK(joint >= 0 && joint < static_cast<int>(motion.joints.size()))
      << "avateer::avatar::" << function << ": joint " << joint << " is outside [0, " << motion.joints.size() << ")";
}

Eigen::Matrix3d local_rotation_unchecked(const BvhJoint& joint, std::span<const double> row) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const BvhChannel c = joint.channels[k];
    if (is_rotation(c)) r = r * channel_rotation(c, row[joint.first_column + k]);
  }
  return r;
}

Eigen::Vector3d local_translation_unchecked(const BvhJoint& joint, std::span<const double> row) {
  Eigen::Vector3d t = joint.offset;
  for (std::size_t k = 0; k < joint.channels.size(); ++k) {
    const BvhChannel c = joint.channels[k];
    if (is_position(c)) t[axis_of(c)] = row[joint.first_column + k];
  }
  return t;
}

}  // namespace

Eigen::Matrix3d channel_rotation(BvhChannel channel, double degrees) {
  AVATEER_CHECK(is_rotation(channel)) << "avateer::avatar::channel_rotation: " << to_string(channel) << " is not a rotation";
  const double a = degrees * (std::numbers::pi / 180.0);
  const double c = std::cos(a);
  const double s = std::sin(a);
  Eigen::Matrix3d r;
  switch (axis_of(channel)) {
    case 0: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

Eigen::Matrix3d local_rotation(const BvhMotion& motion, int joint, std::span<const double> row) {
  check_joint("local_rotation", motion, joint);
  check_row("local_rotation", motion, row);
  return local_rotation_unchecked(motion.joints[joint], row);
}

Eigen::Vector3d local_translation(const BvhMotion& motion, int joint, std::span<const double> row) {
  check_joint("local_translation", motion, joint);
  check_row("local_translation", motion, row);
  return local_translation_unchecked(motion.joints[joint], row);
}

void pose_from_channels(const BvhMotion& motion, std::span<const double> row, Pose& out) {
  check_row("pose_from_channels", motion, row);
  const std::size_t n = motion.joints.size();
  out.positions.resize(n);
  out.rotations.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const BvhJoint& joint = motion.joints[j];
    const Eigen::Matrix3d r_local = local_rotation_unchecked(joint, row);
    const Eigen::Vector3d t_local = local_translation_unchecked(joint, row);
    if (joint.parent) {
      const auto p = static_cast<std::size_t>(*joint.parent);
      AVATEER_CHECK(p < j) << "avateer::avatar::pose_from_channels: joint " << j << " has parent " << p
                           << ": parents must come before their children";
      out.positions[j] = out.positions[p] + out.rotations[p] * t_local;
      out.rotations[j] = out.rotations[p] * r_local;
    } else {
      out.positions[j] = t_local;
      out.rotations[j] = r_local;
    }
  }
}

Pose pose_from_channels(const BvhMotion& motion, std::span<const double> row) {
  Pose pose;
  pose_from_channels(motion, row, pose);
  return pose;
}

void pose_at(const BvhMotion& motion, int frame, Pose& out) { pose_from_channels(motion, motion.frame(frame), out); }

Pose pose_at(const BvhMotion& motion, int frame) {
  Pose pose;
  pose_at(motion, frame, pose);
  return pose;
}

std::vector<double> rest_channels(const BvhMotion& motion) {
  std::vector<double> row(static_cast<std::size_t>(motion.channel_count), 0.0);
  for (const BvhJoint& joint : motion.joints) {
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      const BvhChannel c = joint.channels[k];
      const std::size_t column = static_cast<std::size_t>(joint.first_column) + k;
      AVATEER_CHECK(column < row.size()) << "avateer::avatar::rest_channels: joint " << joint.name << " has a column beyond channel_count "
                                         << motion.channel_count;
      if (is_position(c)) row[column] = joint.offset[axis_of(c)];
    }
  }
  return row;
}

Pose rest_pose(const BvhMotion& motion) { return pose_from_channels(motion, rest_channels(motion)); }

std::vector<std::optional<Eigen::Vector3d>> end_site_positions(const BvhMotion& motion, const Pose& pose) {
  AVATEER_CHECK(pose.positions.size() == motion.joints.size() && pose.rotations.size() == motion.joints.size())
      << "avateer::avatar::end_site_positions: the pose has " << pose.positions.size() << " joints, the motion " << motion.joints.size();
  std::vector<std::optional<Eigen::Vector3d>> out(motion.joints.size());
  for (std::size_t j = 0; j < motion.joints.size(); ++j) {
    if (const auto& e = motion.joints[j].end_site) out[j] = pose.positions[j] + pose.rotations[j] * *e;
  }
  return out;
}

int frame_at_time(const BvhMotion& motion, double seconds) {
  if (motion.frame_count <= 0 || !(motion.frame_time > 0.0) || !(seconds > 0.0)) return 0;
  const double f = std::round(seconds / motion.frame_time);
  if (!(f < static_cast<double>(motion.frame_count - 1))) return motion.frame_count - 1;
  return static_cast<int>(f);
}

}  // namespace avateer::avatar
