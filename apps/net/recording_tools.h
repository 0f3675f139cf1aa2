// avateer-net dump and merge: a recording decoded as JSON, and recordings joined into one.
//
// `avateer-net dump FILE` writes one JSON document (keys in this order) to stdout: what the C++
// decoders (data_schema/wire.h, net/assets.h) read from every message of a recording. It is what
// tests/data-schema/python_consumer_test.py compares a consumer written from the documents with.
//   {"file", "start_wall_clock_ns", "patterns": [...],
//    "messages": [{"subject", "time_offset_ns", "payload_bytes", "type", <fields of the type>}],
//    "assets": [{"room", "user", "id", "kind", "size", "sha256", "chunks"}]}
// "type" and its fields (numbers as decoded: floats widened exactly to doubles, landmarks the
// decoded pixels; an absent optional is null):
//   SkeletonFrame    user, sequence, capture_time_ns, joints: [{position [x,y,z], orientation
//                    (9 floats column-major, or null), confidence}]
//   FaceFrame        user, sequence, capture_time_ns, image_width, image_height, template_id,
//                    landmarks [[x,y]...] ([] without a face), visible [bool...] or null,
//                    head_pose {rotation [w,x,y,z], translation [x,y,z]} or null,
//                    weights [[name, value]...], fit_quality
//   TextureFrame     user, face_sequence, jpeg_bytes, jpeg_sha256
//   ChannelAnnounce  user, room, streams ["body"|"face"|"texture"...], template_id, avatar_id (null
//                    when none), assets [{id, kind, sha256, size}], wall_clock_offset_ns,
//                    announce_period_ms, sequence
//   asset_reply      (a payload starting "AVR1" on an asset subject) status ("ok", ...),
//                    total_bytes, chunk, chunk_count, chunk_bytes, payload_bytes
//   asset_request    (any other payload on an asset subject) chunk
//   who              (avateer.<room>._who) nothing more
//   other            any other subject or payload: nothing more
// A message its decoder refuses keeps its type and gets "error" (the message) instead of fields.
// "assets" lists every asset whose chunks the recording carries (recording.md, "Assets in a
// recording"), joined with net::AssetJoiner and checked against the latest announce before them
// that lists the id: kind from that announce, size and sha256 of the joined bytes; or "error".
//
// `avateer-net merge IN... --out FILE` writes one recording holding every message of the inputs:
// the earliest start_wall_clock_ns is the start, each input's offsets are shifted by how much
// later it started, messages are ordered by the shifted offset (stable: by input, then recorded
// order), and the patterns are the inputs' patterns, each once, in order of appearance.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::apps {

// The dump of `file` as JSON text (see above). Fails only when the file is not a valid recording.
Result<std::string> dump_recording_json(const std::filesystem::path& file);

// Reads every input and writes the merged recording atomically. Fails (the reader's or writer's
// error) when an input is not a valid recording or the result breaks a recording rule (more than
// 256 patterns, an offset above the limit).
Status merge_recordings(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& out);

}  // namespace avateer::apps
