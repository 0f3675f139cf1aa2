// avateer/avatar_runtime/bvh.h — BVH motion capture: the joint hierarchy and its motion, as read.
//
// A `BvhMotion` is one .bvh file held in memory: the joint tree of its HIERARCHY section and the
// frames of its MOTION section. It is a plain value (copyable, comparable); nothing in it refers to
// the file once read. Forward kinematics on it is in bvh_kinematics.h.
//
//   BvhReadOptions options;
//   options.metres_per_unit = kCmuMetresPerUnit;          // CMU ASF units → metres
//   Result<BvhMotion> m = read_bvh("131_01.bvh", options);
//   if (!m) return m.error();                               // message names file, line and field
//   Pose p = pose_at(m.value(), 10);                        // bvh_kinematics.h
//
// What the reader accepts (and the choices it makes):
// - Layout: any whitespace between tokens (spaces, tabs, LF, CRLF or a lone CR, blank lines, a
//   UTF-8 byte-order mark at the start). `{` and `}` are tokens of their own even when glued to a
//   word. Keywords are case-sensitive (HIERARCHY, ROOT, JOINT, End, OFFSET, CHANNELS, MOTION,
//   Frames:, Frame Time:; the colons may stand apart); "Site" and channel names are not
//   (Xrotation = XROTATION). A joint's name is the rest of its ROOT/JOINT line up to `{`, with its
//   words joined by one space.
// - Channels: 0 to 6 per joint on ANY joint (not only the root), each kind at most once, in any
//   order; the order is kept as declared. OFFSET and CHANNELS come once each, before the joint's
//   children. An End Site has an OFFSET only; a joint has at most one End Site.
// - Several ROOTs: accepted. Each starts a tree of its own (parent == nullopt) and its channels
//   follow the previous tree's in every motion row, in file order.
// - MOTION: `Frames: N` (N >= 0), `Frame Time: T` (seconds, T > 0), then exactly N rows, one per
//   line, each with exactly channel_count numbers. Blank lines are skipped; anything after the
//   last row other than whitespace is an error.
// - Numbers: decimal or scientific notation (".0083333", "1.87e-05", "+3"), finite, and of
//   magnitude at most kMaxBvhAbsValue; NaN, inf and overflowing numbers are refused.
//
// Units (DESIGN.md: "convert to metres at the reader"): the reader multiplies every OFFSET, every
// End Site offset and every position-channel value by `BvhReadOptions::metres_per_unit` (default 1:
// the file's own units are kept) and records the factor in `BvhMotion::metres_per_unit`. Pass the
// dataset's factor to get metres: kCmuMetresPerUnit for CMU ASF-unit files, kCentimetre for the
// Bandai Namco set, 1 for files already in metres. Rotation channels stay in degrees, as in the file.
// Axes are the file's (both shared datasets are right-handed, +Y up).
//
// Failure: parse_bvh / read_bvh never throw or print. Errors are kIo (file cannot be read),
// kTooLarge (over a BvhReadOptions limit, checked before allocating), kParse (syntax: unknown
// keyword, missing brace, truncated input, a missing MOTION section) or kInvalid (well-formed but
// wrong: duplicate joint names, channel counts that disagree, NaN, a negative frame count, a row of
// the wrong length). `Error::source` is the path or label; for everything found in the text,
// `Error::field` starts with the 1-based line of the keyword or row at fault, e.g.
//   field "line 57: joint \"LeftArm\": CHANNELS"
//   what  "declares 3 channels but lists 2: expected a channel name (Xposition ... Zrotation), found \"JOINT\""
//   field "line 190: frame 3: column 8 (joint \"Spine\": Xrotation)"   what "expected a finite number, found \"nan\""
// (a size over max_file_bytes has an empty field; a bad option has field "options.<name>").
//
// Thread safety: values and free functions; concurrent reads of one BvhMotion are safe.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::avatar {

// Length of one CMU ASF unit in metres: (1 / 0.45) inch = 0.0254 / 0.45 m ≈ 5.644 cm
// (mocap.cs.cmu.edu FAQ; matches the offset ratio of scaled_131_01.bvh to 131_01.bvh).
inline constexpr double kCmuMetresPerUnit = 0.0254 / 0.45;
// One centimetre in metres (the Bandai Namco Research Motion dataset).
inline constexpr double kCentimetre = 0.01;

// Largest magnitude accepted for any number in a BVH file (file units or degrees). Far above any
// real capture (1e12 cm is 10 million km), it keeps forward kinematics finite for every file the
// reader accepts.
inline constexpr double kMaxBvhAbsValue = 1e12;
// Default limit on the file size: 256 MiB (the largest shared clip is 2.4 MB).
inline constexpr std::size_t kMaxBvhFileBytes = std::size_t{256} << 20;

// One degree of freedom of a joint, as named in a CHANNELS line.
enum class BvhChannel : std::uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation,
};

// "Xposition" ... "Zrotation", the spelling of the BVH format.
const char* to_string(BvhChannel channel);
bool is_position(BvhChannel channel);  // Xposition, Yposition, Zposition
bool is_rotation(BvhChannel channel);  // Xrotation, Yrotation, Zrotation
int axis_of(BvhChannel channel);       // 0 for X, 1 for Y, 2 for Z

// One ROOT or JOINT of the hierarchy.
struct BvhJoint {
  std::string name;                                  // unique within the file
  std::optional<int> parent;                         // index into BvhMotion::joints; nullopt for a ROOT
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // OFFSET × metres_per_unit, in the parent's frame
  std::vector<BvhChannel> channels;                  // in file order (0 to 6, each kind at most once)
  int first_column = 0;                              // column of channels[0] in a motion row
  std::optional<Eigen::Vector3d> end_site;           // End Site OFFSET × metres_per_unit, if any
  int line = 0;                                      // 1-based line of its ROOT/JOINT keyword

  bool operator==(const BvhJoint&) const = default;
};

// A whole BVH file. Invariants (established by the reader, relied on by bvh_kinematics.h):
// joints are in file (depth-first) order, so every parent index is smaller than its child's;
// channel columns are consecutive in that order and sum to channel_count (>= 1);
// values.size() == frame_count * channel_count; every value is finite.
struct BvhMotion {
  std::vector<BvhJoint> joints;
  int frame_count = 0;      // "Frames:"
  double frame_time = 0.0;  // "Frame Time:", seconds per frame (> 0)
  int channel_count = 0;    // numbers per motion row
  // frame_count x channel_count, row-major, one row per frame. Columns follow the joints' channels
  // in file order. Rotation channels in degrees; position channels × metres_per_unit.
  std::vector<double> values;
  double metres_per_unit = 1.0;  // the factor the reader applied (BvhReadOptions)

  // Row `frame` of `values` (channel_count numbers). Requires 0 <= frame < frame_count; otherwise a
  // programmer error: prints the values and aborts.
  std::span<const double> frame(int frame) const;

  // The index of the joint called `name` (exact match), or nullopt.
  std::optional<int> find_joint(std::string_view name) const;

  bool operator==(const BvhMotion&) const = default;
};

// How to read, and the limits that keep hostile input from exhausting memory. Each limit is
// checked before the memory it guards is allocated; exceeding one is kTooLarge.
struct BvhReadOptions {
  double metres_per_unit = 1.0;                   // > 0, finite, <= 1000; applied to offsets and positions
  std::size_t max_file_bytes = kMaxBvhFileBytes;  // size of the text
  int max_joints = 1024;                          // ROOTs + JOINTs (End Sites not counted); channels <= 6 x this
  int max_depth = 128;                            // nesting of { } in the hierarchy
  int max_frames = 2'000'000;                     // "Frames:" (4.6 h at 120 fps)
  std::int64_t max_values = 64'000'000;           // frame_count x channel_count (512 MB of doubles)
};

// Parses BVH text. `source` names the input in errors (a path, or a label such as "<memory>").
// Fails as described at the top of this header; an invalid option is kInvalid with field
// "options.<name>".
Result<BvhMotion> parse_bvh(std::string_view text, const std::string& source, const BvhReadOptions& options = {});

// Reads and parses a .bvh file (size checked against options.max_file_bytes before reading).
// Errors name the path as their source.
Result<BvhMotion> read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {});

}  // namespace avateer::avatar
