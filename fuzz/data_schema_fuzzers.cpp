// libFuzzer targets for every data-schema reader of untrusted bytes. One source, one target per
// parser: AVATEER_FUZZ_TARGET selects which (set by fuzz/CMakeLists.txt).
//
// Each target parses; when parsing succeeds, it writes the value back and parses that again, and
// the second parse must succeed too (a writer never produces what its reader refuses). The
// verdict (fuzz_target.h) is the first parse's; for "recording", the strict read's.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/dataset.h"
#include "avateer/data_schema/dlib_xml.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/data_schema/model_container.h"
#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/template_manifest.h"
#include "avateer/data_schema/wire.h"
#include "fuzz_target.h"

namespace {

using namespace avateer::schema;

[[noreturn]] void writer_reader_disagree() { std::abort(); }

template <class T, class Parse, class Format>
avateer::Status roundtrip_text(std::string_view text, Parse parse, Format format) {
  auto a = parse(text, "fuzz");
  if (!a) return a.error();
  auto t = format(a.value());
  if (!t) return avateer::Ok{};  // e.g. a value the writer's stricter checks refuse
  auto b = parse(t.value(), "fuzz-again");
  if (!b) writer_reader_disagree();
  return avateer::Ok{};
}

}  // namespace

avateer::Status avateer::fuzz::run_one(std::span<const std::uint8_t> bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const std::string_view target = AVATEER_FUZZ_TARGET;
  if (target == "pts") {
    return roundtrip_text<Eigen::MatrixX2d>(text, parse_pts, [](const Eigen::MatrixX2d& p) { return format_pts(p); });
  } else if (target == "dlib_xml") {
    return roundtrip_text<DlibDataset>(text, parse_dlib_xml, [](const DlibDataset& d) { return format_dlib_xml(d, {.integer_coordinates = false}); });
  } else if (target == "annotation") {
    return roundtrip_text<Annotation>(text, parse_annotation, [](const Annotation& a) { return format_annotation(a); });
  } else if (target == "template_manifest") {
    return roundtrip_text<TemplateManifest>(text, parse_template_manifest, [](const TemplateManifest& m) { return format_template_manifest(m); });
  } else if (target == "dataset") {
    return roundtrip_text<DatasetManifest>(text, parse_dataset, [](const DatasetManifest& d) { return format_dataset(d); });
  } else if (target == "model_container") {
    ContainerLimits limits;
    limits.max_total_bytes = 1 << 20;
    limits.max_block_bytes = 1 << 20;
    auto c = decode_container(bytes, "fuzz", limits);
    if (c) {
      auto again = encode_container(*c, limits);
      if (!again || !decode_container(*again, "fuzz-again", limits)) writer_reader_disagree();
      // Walk each block with the primitive reader, as format code would.
      for (const Block& b : c->blocks) {
        ByteReader r(b.bytes, b.name);
        (void)r.u32("n");
        (void)r.f64_array("values", 1 << 16);
        (void)r.string("label");
        (void)r.i32_array("indices", 1 << 16);
      }
    }
    return fuzz::verdict(c);
  } else if (target == "skeleton_frame") {
    auto f = decode_skeleton_frame(bytes, "fuzz");
    if (f && !decode_skeleton_frame(encode_skeleton_frame(*f).value(), "again")) writer_reader_disagree();
    return fuzz::verdict(f);
  } else if (target == "face_frame") {
    auto f = decode_face_frame(bytes, "fuzz");
    if (f) {
      auto again = encode_face_frame(*f);
      if (!again || !decode_face_frame(*again, "again")) writer_reader_disagree();
    }
    return fuzz::verdict(f);
  } else if (target == "texture_frame") {
    auto f = decode_texture_frame(bytes, "fuzz");
    if (f && !decode_texture_frame(encode_texture_frame(*f).value(), "again")) writer_reader_disagree();
    return fuzz::verdict(f);
  } else if (target == "channel_announce") {
    auto f = decode_channel_announce(bytes, "fuzz");
    if (f && !decode_channel_announce(encode_channel_announce(*f).value(), "again")) writer_reader_disagree();
    return fuzz::verdict(f);
  } else if (target == "recording") {
    // Strict, then salvaging: whatever either accepts re-encodes (as a complete file) and reads
    // back equal, and a strict success is also a salvage success with the same messages.
    auto strict = decode_recording(bytes, "fuzz");
    auto salvaged = decode_recording(bytes, "fuzz", {.allow_truncated_tail = true});
    if (strict && (!salvaged || salvaged->messages != strict->messages || salvaged->truncation)) writer_reader_disagree();
    if (salvaged) {
      auto again = encode_recording(*salvaged);
      if (!again) writer_reader_disagree();
      auto back = decode_recording(*again, "fuzz-again");
      if (!back || back->header != salvaged->header || back->messages != salvaged->messages) writer_reader_disagree();
    }
    return fuzz::verdict(strict);
  }
  std::abort();  // AVATEER_FUZZ_TARGET names no target of this file
}
