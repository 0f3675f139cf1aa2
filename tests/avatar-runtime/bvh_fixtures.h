// Small hand-written BVH texts for the avatar-runtime unit tests, and helpers to check errors.
// Line numbers quoted in the tests refer to the texts exactly as written here (line 1 = HIERARCHY).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <string_view>

#include "avateer/avatar_runtime/bvh.h"

namespace avateer::avatar::testing {

// A 3-joint chain along +Y: Hips (6 channels) → Spine (0,2,0) → Head (0,3,0) → End Site (0,1,0).
// Frame 0: all zero. Frame 1: Hips at (1,0,0), Spine rotated +90 degrees about Z.
inline constexpr std::string_view kChainBvh =
    "HIERARCHY\n"                                                                 // 1
    "ROOT Hips\n"                                                                 // 2
    "{\n"                                                                         // 3
    "  OFFSET 0 0 0\n"                                                            // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"  // 5
    "  JOINT Spine\n"                                                             // 6
    "  {\n"                                                                       // 7
    "    OFFSET 0 2 0\n"                                                          // 8
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"                              // 9
    "    JOINT Head\n"                                                            // 10
    "    {\n"                                                                     // 11
    "      OFFSET 0 3 0\n"                                                        // 12
    "      CHANNELS 3 Zrotation Xrotation Yrotation\n"                            // 13
    "      End Site\n"                                                            // 14
    "      {\n"                                                                   // 15
    "        OFFSET 0 1 0\n"                                                      // 16
    "      }\n"                                                                   // 17
    "    }\n"                                                                     // 18
    "  }\n"                                                                       // 19
    "}\n"                                                                         // 20
    "MOTION\n"                                                                    // 21
    "Frames: 2\n"                                                                 // 22
    "Frame Time: 0.04\n"                                                          // 23
    "0 0 0 0 0 0 0 0 0 0 0 0\n"                                                   // 24
    "1 0 0 0 0 0 90 0 0 0 0 0\n";                                                 // 25

// kChainBvh with `from` replaced by `to` (the first occurrence; `from` must occur).
inline std::string replaced(std::string_view text, std::string_view from, std::string_view to) {
  std::string s(text);
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture does not contain: " << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

inline bool contains(const std::string& s, std::string_view part) { return s.find(part) != std::string::npos; }

// Parses text that must fail, and returns the error (a placeholder error when it parsed).
inline Error parse_failure(std::string_view text, const BvhReadOptions& options = {}) {
  Result<BvhMotion> r = parse_bvh(text, "test.bvh", options);
  EXPECT_FALSE(r.ok()) << "parsed, but should have failed:\n" << text.substr(0, 400);
  if (r.ok()) return Error(ErrorKind::kIo, "", "", "(parsed)");
  return r.error();
}

}  // namespace avateer::avatar::testing
