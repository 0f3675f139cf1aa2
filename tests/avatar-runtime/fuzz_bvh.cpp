// libFuzzer target for the BVH reader (parse_bvh), registered as `bvh`; seed corpus fuzz/corpus/bvh/.
//
// Each input is parsed; when it parses, the invariants bvh.h promises are checked (parents before
// children, consecutive channel columns, values.size() == frames x channels, every value finite),
// and forward kinematics runs on the rest pose and on a few frames, whose results must be finite
// (bvh_kinematics.h promises that for every motion the reader accepts). A broken promise aborts.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/avatar_runtime/bvh.h"
#include "avateer/avatar_runtime/bvh_kinematics.h"
#include "fuzz_target.h"

namespace {

using namespace avateer::avatar;
using avateer::Result;

void require(bool condition) {
  if (!condition) std::abort();
}

void check_pose(const BvhMotion& m, const Pose& p) {
  require(p.joint_count() == static_cast<int>(m.joints.size()));
  for (int j = 0; j < p.joint_count(); ++j) {
    require(p.positions[j].allFinite());
    require(p.rotations[j].allFinite());
  }
  for (const auto& e : end_site_positions(m, p)) require(!e || e->allFinite());
}

void check_motion(const BvhMotion& m) {
  require(!m.joints.empty());
  require(m.channel_count >= 1);
  require(m.frame_count >= 0 && m.frame_time > 0.0 && std::isfinite(m.frame_time));
  int column = 0;
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const BvhJoint& joint = m.joints[j];
    require(!joint.parent || (*joint.parent >= 0 && static_cast<std::size_t>(*joint.parent) < j));
    require(joint.first_column == column);
    require(joint.channels.size() <= 6);
    require(joint.offset.allFinite());
    require(!joint.end_site || joint.end_site->allFinite());
    column += static_cast<int>(joint.channels.size());
  }
  require(column == m.channel_count);
  require(m.values.size() == static_cast<std::size_t>(m.frame_count) * static_cast<std::size_t>(m.channel_count));
  for (double v : m.values) require(std::isfinite(v));
}

}  // namespace

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  // Keep the fuzzer's inputs small and its limits tight, so that each run is fast.
  BvhReadOptions options;
  options.max_file_bytes = 1 << 20;
  Result<BvhMotion> r = parse_bvh(text, "fuzz", options);
  if (!r) {
    require(!r.error().message().empty());
    return r.error();
  }
  const BvhMotion& m = r.value();
  check_motion(m);
  Pose pose = rest_pose(m);
  check_pose(m, pose);
  const int step = m.frame_count > 8 ? m.frame_count / 8 : 1;
  for (int f = 0; f < m.frame_count; f += step) {
    pose_at(m, f, pose);
    check_pose(m, pose);
  }
  // The same text read with another unit factor gives the same rotations.
  options.metres_per_unit = 0.01;
  Result<BvhMotion> scaled = parse_bvh(text, "fuzz-scaled", options);
  require(scaled.ok());
  if (m.frame_count > 0) require(pose_at(scaled.value(), 0).rotations == pose_at(m, 0).rotations);
  return avateer::Ok{};
}
