// avateer/blendshapes/semantic_groups.h — the names of the semantic vertex groups of a template.
//
// A template manifest's `groups` map names to vertex sets. These are the names avateer knows: the
// blendshape generator (auto_blendshapes.h) deforms these regions, every shape declares some of
// them as its region, and the shipped manifests (the default template, MediaPipe's canonical face)
// define them. "Left" and "right" are the FACE'S OWN left and right: left is +X in template space
// (the viewer's right). Groups may overlap (a lip vertex is in `mouth` and in `upper_lip`).
// A template may define more groups; the generator needs the required ones.
#pragma once

#include <array>
#include <string_view>

namespace avateer::face::groups {

inline constexpr std::string_view kFace = "face";           // every vertex of the face surface
inline constexpr std::string_view kForehead = "forehead";   // above the brows
inline constexpr std::string_view kLeftBrow = "left_brow";  // the brow and the skin it moves
inline constexpr std::string_view kRightBrow = "right_brow";
inline constexpr std::string_view kLeftEye = "left_eye";  // the eye opening, lids and the skin around them
inline constexpr std::string_view kRightEye = "right_eye";
inline constexpr std::string_view kLeftUpperLid = "left_upper_lid";  // the upper lid's margin and fold
inline constexpr std::string_view kLeftLowerLid = "left_lower_lid";
inline constexpr std::string_view kRightUpperLid = "right_upper_lid";
inline constexpr std::string_view kRightLowerLid = "right_lower_lid";
inline constexpr std::string_view kNose = "nose";           // bridge, tip, wings, nostrils
inline constexpr std::string_view kUpperLip = "upper_lip";  // the upper lip and its skin up to the nose
inline constexpr std::string_view kLowerLip = "lower_lip";  // the lower lip and its skin down to the chin fold
inline constexpr std::string_view kMouth = "mouth";         // both lips, the corners and the skin around them
inline constexpr std::string_view kLeftCheek = "left_cheek";
inline constexpr std::string_view kRightCheek = "right_cheek";
inline constexpr std::string_view kJaw = "jaw";  // what moves when the jaw opens: chin, jawline, lower lip
inline constexpr std::string_view kChin = "chin";

inline constexpr std::array<std::string_view, 18> kRequired = {kFace,         kForehead,     kLeftBrow,      kRightBrow,     kLeftEye, kRightEye,
                                                               kLeftUpperLid, kLeftLowerLid, kRightUpperLid, kRightLowerLid, kNose,    kUpperLip,
                                                               kLowerLip,     kMouth,        kLeftCheek,     kRightCheek,    kJaw,     kChin};

}  // namespace avateer::face::groups
