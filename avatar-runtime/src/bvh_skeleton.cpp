// A BvhMotion as 17-joint SkeletonFrames (bvh_skeleton.h): units, forward kinematics, the map.
#include "avateer/avatar_runtime/bvh_skeleton.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "avateer/avatar_runtime/bvh_kinematics.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonJoint;

struct UnitCandidate {
  const char* name;
  double metres;
};
constexpr UnitCandidate kUnits[] = {
    {"m", 1.0}, {"cm", kCentimetre}, {"inch", kInch}, {"CMU unit", kCmuMetresPerUnit}, {"mm", 0.001},
};

int index_of(const JointMap& map, SkeletonJoint j) { return map[j]->index; }

// Head joint y minus the lower foot joint's y.
double vertical_extent(const Pose& p, const JointMap& map) {
  const double head = p.positions[index_of(map, SkeletonJoint::kHead)].y();
  const double foot = std::min(p.positions[index_of(map, SkeletonJoint::kLeftFoot)].y(), p.positions[index_of(map, SkeletonJoint::kRightFoot)].y());
  return head - foot;
}

std::string format(const char* fmt, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

}  // namespace

Result<double> parse_units(std::string_view name) {
  if (name == "m") return 1.0;
  if (name == "cm") return kCentimetre;
  if (name == "mm") return 0.001;
  if (name == "inch" || name == "in") return kInch;
  if (name == "cmu") return kCmuMetresPerUnit;
  return Error(ErrorKind::kInvalid, "--units", "units", "expected m, cm, mm, inch or cmu, found \"" + std::string(name) + "\"");
}

Result<UnitChoice> guess_bvh_units(const BvhMotion& motion, const JointMap& map, const std::string& source) {
  for (SkeletonJoint j : {SkeletonJoint::kHead, SkeletonJoint::kLeftFoot, SkeletonJoint::kRightFoot}) {
    if (!map[j] || map[j]->index < 0 || map[j]->index >= static_cast<int>(motion.joints.size())) {
      return Error(ErrorKind::kInvalid, source, "units", "cannot guess the units without a head and both feet: give them (--units)");
    }
  }
  // In file units: undo the reader's factor (FK positions are linear in offsets and positions).
  const double file_scale = motion.metres_per_unit > 0 ? 1.0 / motion.metres_per_unit : 1.0;
  const double rest = vertical_extent(rest_pose(motion), map) * file_scale;
  const double first = motion.frame_count > 0 ? vertical_extent(pose_at(motion, 0), map) * file_scale : 0.0;
  const double extent = std::max(rest, first);
  if (!(extent > 0) || !std::isfinite(extent)) {
    return Error(
        ErrorKind::kInvalid, source, "units",
        format("the head is not above the feet in the rest pose (%.3g units) or frame 0 (%.3g units): give the units (--units)", rest, first));
  }
  const UnitCandidate* best = &kUnits[0];
  double best_score = 1e300;
  for (const UnitCandidate& u : kUnits) {
    const double score = std::abs(std::log(extent * u.metres / kReferenceExtentMetres));
    if (score < best_score) {
      best_score = score;
      best = &u;
    }
  }
  UnitChoice c;
  c.metres_per_unit = best->metres;
  c.unit = best->name;
  c.extent_units = extent;
  c.guessed = true;
  c.reason = "guessed " + std::string(best->name) + ": the head-to-foot extent is " + format("%.4g", extent) + " units (" +
             (rest >= first ? "rest pose" : "frame 0") + "); in " + best->name + " that is " + format("%.3g", extent * best->metres) +
             " m, the nearest to a human figure's " + format("%.2g", kReferenceExtentMetres) + " m (m, cm, inch, CMU unit, mm tried)";
  return c;
}

Result<BvhClip> bvh_to_skeleton(const BvhMotion& motion, const std::string& source, const BvhSkeletonOptions& options) {
  if (motion.joints.empty()) return Error(ErrorKind::kInvalid, source, "joints", "the BVH file has no joints");
  if (options.metres_per_unit && (!(*options.metres_per_unit > 0) || !std::isfinite(*options.metres_per_unit) || *options.metres_per_unit > 1000)) {
    return Error(ErrorKind::kInvalid, source, "options.metres_per_unit", "expected a finite factor in (0, 1000]");
  }
  if (!std::isfinite(options.turn_degrees)) return Error(ErrorKind::kInvalid, source, "options.turn_degrees", "not finite");
  BvhClip clip;
  clip.source = source;
  if (options.joint_map) {
    auto m = resolve_joint_map(*options.joint_map, motion, source);
    if (!m) return m.error();
    clip.joint_map = std::move(m).value();
  } else {
    auto m = match_bvh_joints(motion, source);
    if (!m) return m.error();
    clip.joint_map = std::move(m).value();
  }
  // The factor from the motion's current units to metres.
  double scale = 1.0;
  if (options.metres_per_unit) {
    clip.units.metres_per_unit = *options.metres_per_unit;
    clip.units.unit = "given";
    clip.units.reason = format("given: %.6g m per unit", *options.metres_per_unit);
    scale = *options.metres_per_unit / motion.metres_per_unit;
  } else if (motion.metres_per_unit != 1.0) {
    clip.units.metres_per_unit = motion.metres_per_unit;
    clip.units.unit = "given";
    clip.units.reason = format("converted by the reader: %.6g m per unit", motion.metres_per_unit);
  } else {
    auto g = guess_bvh_units(motion, clip.joint_map, source);
    if (!g) return g.error();
    clip.units = std::move(g).value();
    scale = clip.units.metres_per_unit;
  }
  clip.fps = 1.0 / motion.frame_time;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(options.turn_degrees * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const bool turned = options.turn_degrees != 0;
  bool has_collars = true;
  for (SkeletonJoint c : {SkeletonJoint::kLeftCollar, SkeletonJoint::kRightCollar}) has_collars = has_collars && clip.joint_map[c].has_value();
  clip.frames.reserve(static_cast<std::size_t>(motion.frame_count));
  Pose pose;
  for (int f = 0; f < motion.frame_count; ++f) {
    pose_at(motion, f, pose);
    schema::SkeletonFrame out;
    out.sequence = static_cast<std::uint64_t>(f);
    out.capture_time_ns = static_cast<std::int64_t>(std::llround(f * motion.frame_time * 1e9));
    for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
      const auto& e = clip.joint_map.joints[i];
      if (!e) continue;
      schema::JointSample& s = out.joints[i];
      Eigen::Vector3d p = pose.positions[e->index] * scale;
      if (turned) p = turn * p;
      s.position = p.cast<float>();
      if (options.orientations) {
        Eigen::Matrix3d r = pose.rotations[e->index];
        if (turned) r = turn * r;
        s.orientation = r.cast<float>().eval();
      }
      s.confidence = 1.0f;
    }
    clip.frames.push_back(has_collars ? out : synthesise_collars(out));
  }
  return clip;
}

Result<BvhClip> read_bvh_skeleton(const std::filesystem::path& path, const BvhSkeletonOptions& options, const BvhReadOptions& read_options) {
  BvhReadOptions ro = read_options;
  ro.metres_per_unit = 1.0;
  auto m = read_bvh(path, ro);
  if (!m) return m.error();
  return bvh_to_skeleton(*m, path.string(), options);
}

}  // namespace avateer::avatar
