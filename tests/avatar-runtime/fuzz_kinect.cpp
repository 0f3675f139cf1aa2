// libFuzzer target for the Kinect recording readers and the joint-map reader (kinect.h,
// skeleton.h), registered as `kinect`; seed corpus fuzz/corpus/kinect/. The first byte picks the
// parser ('0' msrc12, '1' utkinect, '2' msr3d, '3' a joint-map JSON; any byte: its value mod 4),
// the rest is the file. When a recording parses, what kinect.h promises is checked: at least one
// frame, every frame valid (check_skeleton), times from 0 and strictly rising, the counts adding
// up. A broken promise aborts.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "avateer/avatar_runtime/kinect.h"
#include "avateer/avatar_runtime/skeleton.h"
#include "fuzz_target.h"

namespace {

using namespace avateer::avatar;

void require(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> input) {
  if (input.empty()) return avateer::Error(avateer::ErrorKind::kParse, "fuzz", "", "empty: no first byte to pick the parser");
  const int which = input[0] % 4;
  const std::string_view text(reinterpret_cast<const char*>(input.data() + 1), input.size() - 1);
  if (which == 3) {
    auto m = parse_joint_map(text, "fuzz.json");
    if (!m) {
      require(!m.error().message().empty());
      return m.error();
    }
    for (int i = 0; i < avateer::schema::kSkeletonJointCount; ++i) {
      const auto j = static_cast<avateer::schema::SkeletonJoint>(i);
      require(m->joints[i].has_value() || j == avateer::schema::SkeletonJoint::kLeftCollar || j == avateer::schema::SkeletonJoint::kRightCollar);
    }
    return avateer::Ok{};
  }
  const KinectFormat format = which == 0 ? KinectFormat::kMsrc12 : which == 1 ? KinectFormat::kUtKinect : KinectFormat::kMsrAction3d;
  KinectReadOptions options;
  options.max_file_bytes = 1 << 20;
  auto clip = parse_kinect(text, format, "fuzz", options);
  if (!clip) {
    require(!clip.error().message().empty());
    return clip.error();
  }
  require(!clip->frames.empty());
  require(clip->frames.size() + clip->untracked_skipped + clip->duplicates_dropped == clip->rows);
  require(clip->frames.front().capture_time_ns == 0);
  for (std::size_t i = 0; i < clip->frames.size(); ++i) {
    require(check_skeleton(clip->frames[i], "fuzz").ok());
    if (i > 0) require(clip->frames[i].capture_time_ns > clip->frames[i - 1].capture_time_ns);
  }
  return avateer::Ok{};
}
