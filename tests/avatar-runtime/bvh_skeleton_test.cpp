// bvh_skeleton.h on hand-written humanoid BVH texts: name matching for CMU-, Mixamo-, Bandai- and
// Blender-style rigs, joint maps, the unit guess, positions, orientations and times.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "avateer/avatar_runtime/bvh_kinematics.h"
#include "avateer/avatar_runtime/bvh_skeleton.h"

namespace avateer::avatar {
namespace {

using schema::SkeletonJoint;

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The names of a rig's joints; "{Side}" becomes Left/Right, "{S}" L/R, "{s}" l/r. An empty name:
// the rig has no such joint.
struct RigNames {
  std::string hips, spine, chest, neck, upper_neck, head;
  std::string collar, shoulder, elbow, wrist, hip, knee, ankle, toe;
};

std::string sided(std::string name, bool left) {
  auto sub = [&](const std::string& key, const std::string& value) {
    for (auto at = name.find(key); at != std::string::npos; at = name.find(key)) name.replace(at, key.size(), value);
  };
  sub("{Side}", left ? "Left" : "Right");
  sub("{S}", left ? "L" : "R");
  sub("{s}", left ? "l" : "r");
  return name;
}

// A humanoid facing +Z (its left on +X), in metres times `unit`: the hips 0.95 above the
// floor, every joint with 3 rotation channels (the root 6), and `frames` frames in which the
// left elbow bends by 10 degrees per frame about Z.
std::string humanoid(const RigNames& n, double unit, int frames = 3, double frame_time = 1.0 / 30) {
  std::ostringstream s;
  s.precision(10);
  int channels = 0;
  std::vector<std::string> motion_cols;  // "p" for position (with value), "r" rotation
  int depth = 1;
  auto pad = [&] { return std::string(static_cast<std::size_t>(depth) * 2, ' '); };
  auto open = [&](const std::string& kind, const std::string& name, double x, double y, double z, bool root = false) {
    s << pad() << kind << " " << name << "\n" << pad() << "{\n";
    ++depth;
    s << pad() << "OFFSET " << x * unit << " " << y * unit << " " << z * unit << "\n";
    if (root) {
      s << pad() << "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
      channels += 6;
    } else {
      s << pad() << "CHANNELS 3 Zrotation Xrotation Yrotation\n";
      channels += 3;
    }
  };
  auto close = [&] {
    --depth;
    s << pad() << "}\n";
  };
  auto end_site = [&](double x, double y, double z) {
    s << pad() << "End Site\n" << pad() << "{\n" << pad() << "  OFFSET " << x * unit << " " << y * unit << " " << z * unit << "\n" << pad() << "}\n";
  };
  int elbow_column = -1;
  s << "HIERARCHY\n";
  depth = 0;
  open("ROOT", n.hips, 0, 0.95, 0, true);
  open("JOINT", n.spine, 0, 0.12, 0);
  open("JOINT", n.chest, 0, 0.2, 0);
  open("JOINT", n.neck, 0, 0.2, 0);
  if (!n.upper_neck.empty()) open("JOINT", n.upper_neck, 0, 0.05, 0);
  open("JOINT", n.head, 0, 0.07, 0);
  end_site(0, 0.15, 0);
  close();
  if (!n.upper_neck.empty()) close();
  close();  // neck
  for (bool left : {true, false}) {
    const double side = left ? 1 : -1;
    if (!n.collar.empty()) open("JOINT", sided(n.collar, left), side * 0.03, 0.18, 0);
    open("JOINT", sided(n.shoulder, left), side * (n.collar.empty() ? 0.18 : 0.15), n.collar.empty() ? 0.18 : 0.0, 0);
    open("JOINT", sided(n.elbow, left), side * 0.28, 0, 0);
    if (left) elbow_column = channels - 3;
    open("JOINT", sided(n.wrist, left), side * 0.25, 0, 0);
    end_site(side * 0.08, 0, 0);
    close();
    close();
    close();
    if (!n.collar.empty()) close();
  }
  close();  // chest
  close();  // spine
  for (bool left : {true, false}) {
    const double side = left ? 1 : -1;
    open("JOINT", sided(n.hip, left), side * 0.1, -0.05, 0);
    open("JOINT", sided(n.knee, left), 0, -0.42, 0);
    open("JOINT", sided(n.ankle, left), 0, -0.42, 0);
    open("JOINT", sided(n.toe, left), 0, -0.05, 0.12);
    end_site(0, 0, 0.05);
    close();
    close();
    close();
    close();
  }
  close();  // hips
  s << "MOTION\nFrames: " << frames << "\nFrame Time: " << frame_time << "\n";
  for (int f = 0; f < frames; ++f) {
    std::vector<double> row(static_cast<std::size_t>(channels), 0.0);
    row[1] = 0.95 * unit;  // Yposition of the root = its offset
    row[0] = 0.01 * f * unit;
    row[static_cast<std::size_t>(elbow_column)] = 10.0 * f;  // left elbow Zrotation
    for (double v : row) s << v << " ";
    s << "\n";
  }
  return s.str();
}

const RigNames kCmu = {"Hips",           "lowerback",   "Chest",       "lowerneck", "Neck",       "Head",        "{Side}Collar",
                       "{Side}Shoulder", "{Side}Elbow", "{Side}Wrist", "{Side}Hip", "{Side}Knee", "{Side}Ankle", "{Side}Toe"};
const RigNames kMixamo = {
    "mixamorig:Hips",        "mixamorig:Spine",          "mixamorig:Spine1",     "mixamorig:Neck",          "",
    "mixamorig:Head",        "mixamorig:{Side}Shoulder", "mixamorig:{Side}Arm",  "mixamorig:{Side}ForeArm", "mixamorig:{Side}Hand",
    "mixamorig:{Side}UpLeg", "mixamorig:{Side}Leg",      "mixamorig:{Side}Foot", "mixamorig:{Side}ToeBase"};
const RigNames kBandai = {"Hips",         "Spine",    "Chest",        "Neck",         "",         "Head",    "Shoulder_{S}", "UpperArm_{S}",
                          "LowerArm_{S}", "Hand_{S}", "UpperLeg_{S}", "LowerLeg_{S}", "Foot_{S}", "Toes_{S}"};
const RigNames kBlender = {"pelvis",        "spine",       "chest",    "neck",      "",         "head",     "",
                           "upper_arm.{S}", "forearm.{S}", "hand.{S}", "thigh.{S}", "shin.{S}", "foot.{S}", "toe.{S}"};

BvhMotion parse(const std::string& text) {
  auto m = parse_bvh(text, "test.bvh");
  EXPECT_TRUE(m) << m.error().message();
  return m ? *m : BvhMotion{};
}

std::string mapped(const JointMap& m, SkeletonJoint j) { return m[j] ? m[j]->name : "(none)"; }

TEST(BvhNames, NormalisingDropsCaseSeparatorsAndNamespaces) {
  EXPECT_EQ(normalise_joint_name("mixamorig:LeftArm"), "leftarm");
  EXPECT_EQ(normalise_joint_name("UpperArm_L"), "upperarml");
  EXPECT_EQ(normalise_joint_name("upper_arm.L"), "upperarml");
  EXPECT_EQ(normalise_joint_name("Left Fore-Arm"), "leftforearm");
  EXPECT_EQ(normalise_joint_name("a:b:RightHand"), "righthand");
  EXPECT_EQ(normalise_joint_name(""), "");
}

TEST(BvhNames, CmuRigShoulderIsTheShoulderAndCollarsAreKept) {
  const BvhMotion m = parse(humanoid(kCmu, 1.0));
  auto map = match_bvh_joints(m, "cmu.bvh");
  ASSERT_TRUE(map) << map.error().message();
  EXPECT_EQ(mapped(*map, SkeletonJoint::kTorso), "Hips");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kNeck), "lowerneck");  // the neck's base, not the mid-neck "Neck"
  EXPECT_EQ(mapped(*map, SkeletonJoint::kHead), "Head");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftCollar), "LeftCollar");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftShoulder), "LeftShoulder");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kRightElbow), "RightElbow");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftWrist), "LeftWrist");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftHip), "LeftHip");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kRightKnee), "RightKnee");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftFoot), "LeftAnkle");
  EXPECT_EQ((*map)[SkeletonJoint::kTorso]->index, 0);
  EXPECT_EQ((*map)[SkeletonJoint::kLeftFoot]->index, *m.find_joint("LeftAnkle"));
}

TEST(BvhNames, MixamoRigShoulderIsTheCollar) {
  const BvhMotion m = parse(humanoid(kMixamo, 1.0));
  auto map = match_bvh_joints(m, "mixamo.bvh");
  ASSERT_TRUE(map) << map.error().message();
  EXPECT_EQ(mapped(*map, SkeletonJoint::kTorso), "mixamorig:Hips");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kNeck), "mixamorig:Neck");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftCollar), "mixamorig:LeftShoulder");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftShoulder), "mixamorig:LeftArm");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kRightElbow), "mixamorig:RightForeArm");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kRightWrist), "mixamorig:RightHand");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftHip), "mixamorig:LeftUpLeg");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kLeftKnee), "mixamorig:LeftLeg");
  EXPECT_EQ(mapped(*map, SkeletonJoint::kRightFoot), "mixamorig:RightFoot");
}

TEST(BvhNames, BandaiAndBlenderRigs) {
  auto bandai = match_bvh_joints(parse(humanoid(kBandai, 1.0)), "bandai.bvh");
  ASSERT_TRUE(bandai) << bandai.error().message();
  EXPECT_EQ(mapped(*bandai, SkeletonJoint::kLeftCollar), "Shoulder_L");
  EXPECT_EQ(mapped(*bandai, SkeletonJoint::kLeftShoulder), "UpperArm_L");
  EXPECT_EQ(mapped(*bandai, SkeletonJoint::kRightElbow), "LowerArm_R");
  EXPECT_EQ(mapped(*bandai, SkeletonJoint::kLeftWrist), "Hand_L");
  EXPECT_EQ(mapped(*bandai, SkeletonJoint::kRightHip), "UpperLeg_R");
  EXPECT_EQ(mapped(*bandai, SkeletonJoint::kLeftKnee), "LowerLeg_L");
  EXPECT_EQ(mapped(*bandai, SkeletonJoint::kLeftFoot), "Foot_L");
  auto blender = match_bvh_joints(parse(humanoid(kBlender, 1.0)), "blender.bvh");
  ASSERT_TRUE(blender) << blender.error().message();
  EXPECT_EQ(mapped(*blender, SkeletonJoint::kTorso), "pelvis");
  EXPECT_EQ(mapped(*blender, SkeletonJoint::kLeftShoulder), "upper_arm.L");
  EXPECT_EQ(mapped(*blender, SkeletonJoint::kRightKnee), "shin.R");
  EXPECT_FALSE((*blender)[SkeletonJoint::kLeftCollar]);  // none: synthesised
  EXPECT_FALSE((*blender)[SkeletonJoint::kRightCollar]);
}

TEST(BvhNames, AMissingJointNamesItAndTheCandidates) {
  RigNames n = kMixamo;
  n.elbow = "mixamorig:{Side}Bend";
  auto map = match_bvh_joints(parse(humanoid(n, 1.0)), "odd.bvh");
  ASSERT_FALSE(map);
  EXPECT_EQ(map.error().source(), "odd.bvh");
  EXPECT_EQ(map.error().field(), "joint \"left_elbow\"");
  EXPECT_TRUE(has(map.error().what(), "elbow, forearm, lowerarm, radius with a left side")) << map.error().what();
  EXPECT_TRUE(has(map.error().what(), "--joint-map"));
}

TEST(BvhNames, AJointMapFileMapsAnOddRig) {
  RigNames n = kMixamo;
  n.elbow = "mixamorig:{Side}Bend";
  const BvhMotion m = parse(humanoid(n, 1.0));
  const std::string text = R"({"torso": "mixamorig:Hips", "neck": "mixamorig:Neck", "head": "mixamorig:Head",
    "left_shoulder": "mixamorig:LeftArm", "left_elbow": "mixamorig:LeftBend", "left_wrist": "mixamorig:LeftHand",
    "right_shoulder": "mixamorig:RightArm", "right_elbow": "mixamorig:RightBend", "right_wrist": "mixamorig:RightHand",
    "left_hip": "mixamorig:LeftUpLeg", "left_knee": "mixamorig:LeftLeg", "left_foot": "mixamorig:LeftFoot",
    "right_hip": "mixamorig:RightUpLeg", "right_knee": "mixamorig:RightLeg", "right_foot": 0})";
  auto file = parse_joint_map(text, "odd.json");
  ASSERT_TRUE(file) << file.error().message();
  auto map = resolve_joint_map(*file, m, "odd.json");
  ASSERT_TRUE(map) << map.error().message();
  EXPECT_EQ((*map)[SkeletonJoint::kLeftElbow]->index, *m.find_joint("mixamorig:LeftBend"));
  EXPECT_EQ((*map)[SkeletonJoint::kRightFoot]->name, "mixamorig:Hips");  // index 0, resolved to its name
  BvhSkeletonOptions o;
  o.joint_map = *file;
  auto clip = bvh_to_skeleton(m, "odd.bvh", o);
  ASSERT_TRUE(clip) << clip.error().message();
  EXPECT_FALSE(clip->joint_map[SkeletonJoint::kLeftCollar]);  // left out of the map: synthesised

  // A name the file lacks, and an index out of range, name the key.
  std::string wrong = text;
  wrong.replace(wrong.find("mixamorig:LeftBend"), 18, "mixamorig:leftbend");
  auto bad = resolve_joint_map(*parse_joint_map(wrong, "odd.json"), m, "odd.json (for odd.bvh)");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().source(), "odd.json (for odd.bvh)");
  EXPECT_EQ(bad.error().field(), "left_elbow");
  EXPECT_TRUE(has(bad.error().what(), "no BVH joint \"mixamorig:leftbend\"")) << bad.error().what();
  EXPECT_TRUE(has(bad.error().what(), "did you mean \"mixamorig:LeftBend\"")) << bad.error().what();
  std::string range = text;
  range.replace(range.find("\"right_foot\": 0"), 15, "\"right_foot\": 999");
  bad = resolve_joint_map(*parse_joint_map(range, "odd.json"), m, "odd.json");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field(), "right_foot");
  EXPECT_TRUE(has(bad.error().what(), "out of range"));
}

TEST(BvhUnits, TheGuessFindsEachUnit) {
  const std::pair<const char*, double> units[] = {{"m", 1.0}, {"cm", 0.01}, {"inch", kInch}, {"CMU unit", kCmuMetresPerUnit}, {"mm", 0.001}};
  for (const auto& [name, metres] : units) {
    for (const RigNames* n : {&kCmu, &kMixamo, &kBandai}) {
      const BvhMotion m = parse(humanoid(*n, 1.0 / metres));
      auto map = match_bvh_joints(m, "t.bvh");
      ASSERT_TRUE(map);
      auto g = guess_bvh_units(m, *map, "t.bvh");
      ASSERT_TRUE(g) << g.error().message();
      EXPECT_EQ(g->unit, name) << g->reason;
      EXPECT_DOUBLE_EQ(g->metres_per_unit, metres);
      EXPECT_TRUE(g->guessed);
      // Head joint at 0.95 + 0.12 + 0.2 + 0.2 + 0.07 (+ 0.05 for CMU's mid-neck), ankles at 0.06.
      EXPECT_GT(g->extent_units * metres, 1.4);
      EXPECT_LT(g->extent_units * metres, 1.6);
      EXPECT_TRUE(has(g->reason, "guessed " + std::string(name))) << g->reason;
    }
  }
}

TEST(BvhUnits, AFlatFigureCannotBeGuessed) {
  // Every joint at the root: no height in the rest pose or frame 0.
  std::string text = humanoid(kBandai, 1.0);
  const BvhMotion m = parse(text);
  BvhMotion flat = m;
  for (BvhJoint& j : flat.joints) {
    j.offset.setZero();
    j.end_site.reset();
  }
  for (int f = 0; f < flat.frame_count; ++f) flat.values[static_cast<std::size_t>(f * flat.channel_count + 1)] = 0;
  auto g = guess_bvh_units(flat, *match_bvh_joints(flat, "flat.bvh"), "flat.bvh");
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().field(), "units");
  EXPECT_TRUE(has(g.error().what(), "--units"));
  EXPECT_EQ(*parse_units("cm"), 0.01);
  EXPECT_EQ(*parse_units("inch"), kInch);
  EXPECT_EQ(*parse_units("m"), 1.0);
  EXPECT_FALSE(parse_units("furlong"));
}

TEST(BvhClip, PositionsOrientationsAndTimesFollowTheFile) {
  const double unit = 100;  // centimetres
  const BvhMotion m = parse(humanoid(kCmu, unit, 4, 0.0083333));
  auto clip = bvh_to_skeleton(m, "cmu.bvh");
  ASSERT_TRUE(clip) << clip.error().message();
  EXPECT_EQ(clip->units.unit, "cm");
  ASSERT_EQ(clip->frames.size(), 4u);
  EXPECT_NEAR(clip->fps, 120.0, 0.01);
  for (int f = 0; f < 4; ++f) {
    const schema::SkeletonFrame& s = clip->frames[static_cast<std::size_t>(f)];
    EXPECT_EQ(s.capture_time_ns, std::llround(f * 0.0083333 * 1e9));
    EXPECT_EQ(s.sequence, static_cast<std::uint64_t>(f));
    const Pose p = pose_at(m, f);
    for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
      const int j = clip->joint_map.joints[i]->index;  // CMU-like: every joint mapped, collars too
      EXPECT_TRUE(s.joints[i].position.isApprox((p.positions[j] * 0.01).cast<float>(), 1e-6f)) << i;
      ASSERT_TRUE(s.joints[i].orientation);
      EXPECT_TRUE(s.joints[i].orientation->isApprox(p.rotations[j].cast<float>(), 1e-6f));
      EXPECT_EQ(s.joints[i].confidence, 1.0f);
    }
  }
  // The left elbow bends: frame 2's left wrist is 20 degrees about Z from the straight arm.
  const auto& f2 = clip->frames[2];
  const Eigen::Vector3f forearm =
      f2.joints[static_cast<int>(SkeletonJoint::kLeftWrist)].position - f2.joints[static_cast<int>(SkeletonJoint::kLeftElbow)].position;
  EXPECT_NEAR(std::atan2(forearm.y(), forearm.x()) * 180 / M_PI, 20.0, 1e-3);
  // Head above the torso, the left shoulder at +x (this figure faces +Z: its left is +X).
  EXPECT_GT(f2.joints[2].position.y(), f2.joints[0].position.y());
  EXPECT_GT(f2.joints[4].position.x(), f2.joints[8].position.x());
}

TEST(BvhClip, GivenUnitsTurnsAndNoOrientations) {
  const BvhMotion m = parse(humanoid(kBlender, 1.0 / kInch));
  BvhSkeletonOptions o;
  o.metres_per_unit = kInch;
  o.orientations = false;
  o.turn_degrees = 180;
  auto clip = bvh_to_skeleton(m, "b.bvh", o);
  ASSERT_TRUE(clip) << clip.error().message();
  EXPECT_FALSE(clip->units.guessed);
  EXPECT_EQ(clip->units.metres_per_unit, kInch);
  auto plain = bvh_to_skeleton(m, "b.bvh", {.metres_per_unit = kInch});
  ASSERT_TRUE(plain);
  const schema::SkeletonFrame& a = plain->frames[1];
  const schema::SkeletonFrame& b = clip->frames[1];
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) {
    EXPECT_FALSE(b.joints[i].orientation);
    // Turned 180 degrees about +Y: x and z negated.
    EXPECT_TRUE(b.joints[i].position.isApprox(Eigen::Vector3f(-a.joints[i].position.x(), a.joints[i].position.y(), -a.joints[i].position.z()), 1e-5f))
        << i;
  }
  // Synthesised collars (no collar joints in this rig): a third of the way to the shoulders.
  const Eigen::Vector3f neck = a.joints[1].position, ls = a.joints[4].position;
  EXPECT_TRUE(a.joints[3].position.isApprox(neck + (ls - neck) / 3.0f, 1e-5f));
  EXPECT_FALSE(a.joints[3].orientation);
  // Bad options.
  EXPECT_FALSE(bvh_to_skeleton(m, "b.bvh", {.metres_per_unit = -1.0}));
  EXPECT_FALSE(bvh_to_skeleton(m, "b.bvh", {.metres_per_unit = std::nan("")}));
}

TEST(BvhClip, AReaderConvertedMotionKeepsItsFactor) {
  const std::string text = humanoid(kCmu, 100);
  auto converted = parse_bvh(text, "c.bvh", {.metres_per_unit = 0.01});
  ASSERT_TRUE(converted);
  auto a = bvh_to_skeleton(*converted, "c.bvh");
  auto b = bvh_to_skeleton(parse(text), "c.bvh");
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(a->units.guessed);
  EXPECT_EQ(b->units.unit, "cm");
  for (int i = 0; i < schema::kSkeletonJointCount; ++i) EXPECT_TRUE(a->frames[1].joints[i].position.isApprox(b->frames[1].joints[i].position, 1e-6f));
  // And the guess on a converted motion finds the file's unit all the same.
  auto g = guess_bvh_units(*converted, a->joint_map, "c.bvh");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->unit, "cm");
}

}  // namespace
}  // namespace avateer::avatar
