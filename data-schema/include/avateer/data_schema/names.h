// avateer/data_schema/names.h — naming rules shared by every format.
//
// - Ids (template ids, avatar ids, asset ids): 1-64 characters of [A-Za-z0-9_.-], not starting
//   with '.' or '-'.
// - Rooms and users (channel names): 1-64 characters of [A-Za-z0-9_-].
// - Blendshape names: 1-64 characters of [A-Za-z0-9_], starting with a letter. A one-sided shape
//   ends in "_L" or "_R" (the face's own left / right: AU12_L raises the left lip corner), and its
//   mirror twin must exist under the other suffix. A symmetric shape has no suffix (AU26).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace avateer::schema {

bool is_valid_id(std::string_view s);
bool is_valid_channel_name(std::string_view s);
bool is_valid_blendshape_name(std::string_view s);

enum class Side { kNone, kLeft, kRight };

// The side a blendshape name declares by its suffix.
Side blendshape_side(std::string_view name);

// The longest NATS subject avateer accepts anywhere (NATS itself has no fixed limit).
inline constexpr std::size_t kMaxNatsSubjectBytes = 1024;

// The generic NATS subject rule, shared by net/ (publish and subscribe) and recordings:
// 1..kMaxNatsSubjectBytes bytes of non-empty '.'-separated tokens, no white space or control
// bytes; with `wildcards`, '*' as a whole token anywhere and '>' as the whole last token.
bool is_valid_nats_subject(std::string_view s, bool wildcards);

// The name of the mirrored shape: "AU12_L" <-> "AU12_R"; a name without a side suffix maps to itself.
std::string mirror_blendshape_name(std::string_view name);

}  // namespace avateer::schema
