// open_body_source (body_source.h): a BodySourceSpec to one of the body sources.
#include <string>

#include "avateer/avatar_runtime/body_source.h"
#include "avateer/avatar_runtime/bvh_skeleton.h"
#include "avateer/avatar_runtime/kinect.h"
#include "avateer/avatar_runtime/openni.h"
#include "avateer/avatar_runtime/skeleton.h"

namespace avateer::avatar {
namespace {

using Kind = BodySourceSpec::Kind;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "body source spec", field, what); }

// The options that belong to another kind than spec.kind: the first one set, by name.
Status check_fields(const BodySourceSpec& s) {
  const bool bvh = s.kind == Kind::kBvh, kinect = s.kind == Kind::kKinect, replay = s.kind == Kind::kReplay;
  const std::string kind = to_string(s.kind);
  auto only = [&](const char* field, const char* kinds) { return invalid(field, std::string("only for ") + kinds + " sources, not " + kind); };
  if (!bvh && !s.units.empty()) return only("units", "bvh");
  if (!bvh && !s.joint_map.empty()) return only("joint_map", "bvh");
  if (!bvh && s.turn_degrees != 0) return only("turn_degrees", "bvh");
  if (!kinect && !s.kinect_format.empty()) return only("kinect_format", "kinect");
  if (!kinect && s.fps != 0) return only("fps", "kinect");
  if (!replay && !s.user.empty()) return only("user", "replay");
  if (s.kind == Kind::kOpenNi && s.loop) return only("loop", "file and synthetic");
  const bool has_file = bvh || kinect || replay;
  if (has_file && s.path.empty()) return invalid("path", "a " + kind + " source needs a file");
  if (!has_file && !s.path.empty()) return invalid("path", "a " + kind + " source reads no file");
  if (kinect && s.kinect_format.empty()) return invalid("kinect_format", "needed for a kinect file: msrc12, utkinect or msr3d");
  return Ok{};
}

Result<std::unique_ptr<BodySource>> open_bvh(const BodySourceSpec& s) {
  BvhSkeletonOptions o;
  o.turn_degrees = s.turn_degrees;
  if (!s.units.empty()) {
    auto u = parse_units(s.units);
    if (!u) return u.error();
    o.metres_per_unit = *u;
  }
  if (!s.joint_map.empty()) {
    auto m = read_joint_map(s.joint_map);
    if (!m) return m.error();
    o.joint_map = *m;
  }
  auto source = open_bvh_source(s.path, o, {.loop = s.loop});
  if (!source && !s.joint_map.empty()) return source.error().with_source(s.joint_map.string() + " (for " + s.path.string() + ")");
  return source;
}

}  // namespace

const char* to_string(BodySourceSpec::Kind kind) {
  switch (kind) {
    case Kind::kBvh: return "bvh";
    case Kind::kKinect: return "kinect";
    case Kind::kReplay: return "replay";
    case Kind::kOpenNi: return "openni";
    case Kind::kSynthetic: return "synthetic";
  }
  return "?";
}

Result<std::unique_ptr<BodySource>> open_body_source(const BodySourceSpec& s) {
  if (Status ok = check_fields(s); !ok) return ok.error();
  switch (s.kind) {
    case Kind::kBvh: return open_bvh(s);
    case Kind::kKinect: {
      auto format = parse_kinect_format(s.kinect_format);
      if (!format) return format.error();
      return open_kinect_source(s.path, *format, {.fps = s.fps}, {.loop = s.loop});
    }
    case Kind::kReplay: return open_replay_source(s.path, {.user = s.user, .loop = s.loop});
    case Kind::kOpenNi: return open_openni_source({});
    case Kind::kSynthetic: return synthetic_walk_source({.loop = s.loop});
  }
  return invalid("kind", "unknown");
}

}  // namespace avateer::avatar
