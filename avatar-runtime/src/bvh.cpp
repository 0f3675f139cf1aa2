#include "avateer/avatar_runtime/bvh.h"
#include "avateer/data_schema/check.h"

#include <cstdlib>
#include <iostream>

namespace avateer::avatar {

const char* to_string(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition: return "Xposition";
    case BvhChannel::kYposition: return "Yposition";
    case BvhChannel::kZposition: return "Zposition";
    case BvhChannel::kXrotation: return "Xrotation";
    case BvhChannel::kYrotation: return "Yrotation";
    case BvhChannel::kZrotation: return "Zrotation";
  }
  return "unknown";
}

bool is_position(BvhChannel channel) {
  return channel == BvhChannel::kXposition || channel == BvhChannel::kYposition || channel == BvhChannel::kZposition;
}

bool is_rotation(BvhChannel channel) { return !is_position(channel); }

int axis_of(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition:
    case BvhChannel::kXrotation: return 0;
    case BvhChannel::kYposition:
    case BvhChannel::kYrotation: return 1;
    case BvhChannel::kZposition:
    case BvhChannel::kZrotation: return 2;
  }
  return 0;
}

std::span<const double> BvhMotion::frame(int frame) const {
  AVATEER_CHECK(frame >= 0 && frame < frame_count && values.size() == static_cast<std::size_t>(frame_count) * static_cast<std::size_t>(channel_count))
      << "avateer::avatar::BvhMotion::frame: frame " << frame << " is outside [0, " << frame_count << ") or values.size() " << values.size()
      << " != frame_count x channel_count " << frame_count << " x " << channel_count;
  return std::span<const double>(values).subspan(static_cast<std::size_t>(frame) * channel_count, channel_count);
}

std::optional<int> BvhMotion::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

}  // namespace avateer::avatar
