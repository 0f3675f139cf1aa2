// The generated blendshapes (auto_blendshapes.h), on the default template and on variants of it
// (groups only, no symmetry map or 68-point map, other units): the shape set, regions, mirrors,
// the behaviour of the key action units, and the errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "avateer/blendshapes/auto_blendshapes.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/names.h"

namespace avateer::face {
namespace {

using schema::BlendshapeGroup;

const FaceTemplate& default_template() {
  static const FaceTemplate t = generate_default_template();
  return t;
}

// The default template's neutral mesh and groups, without morphs.
FaceTemplate bare() { return generate_default_template({.blendshapes = false}); }

Eigen::MatrixX3d delta(const FaceTemplate& t, const std::string& name, double w = 1.0) {
  auto v = evaluate_shape(t, {{name, w}});
  EXPECT_TRUE(v) << name << ": " << v.error().message();
  return v ? Eigen::MatrixX3d(*v - t.neutral) : Eigen::MatrixX3d::Zero(t.vertex_count(), 3);
}

std::vector<char> region_mask(const FaceTemplate& t, const schema::BlendshapeInfo& b) {
  std::vector<char> m(t.vertex_count(), 0);
  for (const std::string& g : b.region) {
    for (int v : t.manifest.groups.at(g)) m[v] = 1;
  }
  return m;
}

int count(const FaceTemplate& t, BlendshapeGroup g) {
  return static_cast<int>(
      std::count_if(t.manifest.blendshapes.begin(), t.manifest.blendshapes.end(), [g](const schema::BlendshapeInfo& b) { return b.group == g; }));
}

Eigen::Vector3d ib(const FaceTemplate& t, const Eigen::MatrixX3d& v, int k) { return v.row(t.manifest.ibug68[k]).transpose(); }

// The eye-centre distance, the unit of the generator's magnitudes.
double eye_distance(const FaceTemplate& t) {
  const Eigen::Vector3d l = (ib(t, t.neutral, 42) + ib(t, t.neutral, 45)) / 2, r = (ib(t, t.neutral, 39) + ib(t, t.neutral, 36)) / 2;
  return (l - r).norm();
}

// Vertices on edges of exactly one triangle.
std::set<int> boundary_vertices(const FaceTemplate& t) {
  std::map<std::pair<int, int>, int> edges;
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = t.triangles(f, c), b = t.triangles(f, (c + 1) % 3);
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::set<int> out;
  for (const auto& [e, k] : edges) {
    if (k == 1) out.insert({e.first, e.second});
  }
  return out;
}

// Distance from p to the polyline through `pts` sorted by x.
double distance_to_polyline(const Eigen::Vector3d& p, std::vector<Eigen::Vector3d> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
  double best = 1e9;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const Eigen::Vector3d d = pts[k + 1] - pts[k];
    const double s = std::clamp((p - pts[k]).dot(d) / std::max(d.squaredNorm(), 1e-30), 0.0, 1.0);
    best = std::min(best, (p - (pts[k] + s * d)).norm());
  }
  for (const auto& q : pts) best = std::min(best, (p - q).norm());
  return best;
}

// Triangles whose normal turns by more than 90 degrees from the neutral mesh's (flipped).
int flipped_triangles(const FaceTemplate& t, const Eigen::MatrixX3d& v) {
  int flips = 0;
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    auto normal = [&](const Eigen::MatrixX3d& p) {
      const Eigen::Vector3d a = p.row(t.triangles(f, 0)), b = p.row(t.triangles(f, 1)), c = p.row(t.triangles(f, 2));
      return Eigen::Vector3d((b - a).cross(c - a));
    };
    if (normal(t.neutral).dot(normal(v)) <= 0) ++flips;
  }
  return flips;
}

TEST(AutoBlendshapes, DefaultTemplateHasEveryFamily) {
  const FaceTemplate& t = default_template();
  EXPECT_GE(count(t, BlendshapeGroup::kAnthropometric), 12);
  EXPECT_GE(count(t, BlendshapeGroup::kExpression), 20);
  EXPECT_EQ(count(t, BlendshapeGroup::kCaricature), 1);
  for (const char* name : {"face_width", "face_height", "eye_size", "eye_spacing", "eye_height", "nose_width", "nose_length", "nose_bridge",
                           "mouth_width", "mouth_height", "lip_thickness", "jaw_width", "brow_height"}) {
    const auto* b = t.manifest.find_blendshape(name);
    ASSERT_NE(b, nullptr) << name;
    EXPECT_EQ(b->group, BlendshapeGroup::kAnthropometric) << name;
  }
  for (const char* au : {"AU1", "AU2", "AU4", "AU5", "AU6", "AU7", "AU12", "AU14", "AU15", "AU20", "AU45"}) {
    for (const char* side : {"_L", "_R"}) {
      const auto* b = t.manifest.find_blendshape(std::string(au) + side);
      ASSERT_NE(b, nullptr) << au << side;
      EXPECT_EQ(b->group, BlendshapeGroup::kExpression);
    }
    EXPECT_EQ(t.manifest.find_blendshape(au), nullptr) << au << " is one-sided";
  }
  for (const char* au : {"AU9", "AU10", "AU17", "AU23", "AU25", "AU26", "AU27", "AU43"}) {
    ASSERT_NE(t.manifest.find_blendshape(au), nullptr) << au;
    EXPECT_EQ(t.manifest.find_blendshape(au)->group, BlendshapeGroup::kExpression);
  }
  ASSERT_NE(t.manifest.find_blendshape("caricature"), nullptr);
}

TEST(AutoBlendshapes, FapControlsCombineActionUnits) {
  const FaceTemplate& t = default_template();
  // Jaw, lip corners, brows, eyelids, each a combination of expression shapes.
  const char* required[] = {"open_jaw",          "raise_cornerlip_L", "raise_cornerlip_R", "stretch_cornerlip_L", "stretch_cornerlip_R",
                            "raise_i_eyebrow_L", "raise_i_eyebrow_R", "raise_m_eyebrow_L", "raise_o_eyebrow_R",   "squeeze_eyebrow_L",
                            "close_t_eyelid_L",  "close_t_eyelid_R",  "close_b_eyelid_L",  "depress_chin"};
  for (const char* name : required) {
    const auto* b = t.manifest.find_blendshape(name);
    ASSERT_NE(b, nullptr) << name;
    EXPECT_EQ(b->group, BlendshapeGroup::kFap) << name;
    ASSERT_FALSE(b->combination.empty()) << name;
    EXPECT_EQ(t.find_morph(name), nullptr) << name << " must not have a morph of its own";
    for (const auto& [part, w] : b->combination) {
      const auto* p = t.manifest.find_blendshape(part);
      ASSERT_NE(p, nullptr) << part;
      EXPECT_EQ(p->group, BlendshapeGroup::kExpression) << name << " combines " << part;
      for (const std::string& g : p->region) EXPECT_NE(std::find(b->region.begin(), b->region.end(), g), b->region.end()) << name << " misses " << g;
    }
  }
  EXPECT_EQ(t.manifest.find_blendshape("raise_cornerlip_L")->combination.count("AU12_L"), 1u);
  EXPECT_EQ(t.manifest.find_blendshape("raise_cornerlip_R")->combination.count("AU12_R"), 1u);
  EXPECT_EQ(t.manifest.find_blendshape("open_jaw")->combination.count("AU26"), 1u);
  // A FAP moves what its parts move: close_t_eyelid_L is the left blink.
  EXPECT_EQ(delta(t, "close_t_eyelid_L"), delta(t, "AU45_L"));
}

TEST(AutoBlendshapes, EveryShapeIsZeroAtZeroWeightAndMovesOnlyInsideItsRegion) {
  const FaceTemplate& t = default_template();
  const double L = eye_distance(t);
  for (const auto& b : t.manifest.blendshapes) {
    EXPECT_EQ(evaluate_shape(t, {{b.name, 0.0}}).value(), t.neutral) << b.name;
    const Eigen::MatrixX3d d = delta(t, b.name);
    const std::vector<char> inside = region_mask(t, b);
    for (int i = 0; i < t.vertex_count(); ++i) {
      if (!inside[i]) {
        ASSERT_EQ(d.row(i).norm(), 0.0) << b.name << " moves vertex " << i << " outside its region";
      }
    }
    EXPECT_GT(d.rowwise().norm().maxCoeff(), 0.02 * L) << b.name << " hardly moves";
    EXPECT_LT(d.rowwise().norm().maxCoeff(), 0.7 * L) << b.name << " moves too far";
  }
}

TEST(AutoBlendshapes, OneSidedShapesAreExactMirrorsAndSymmetricShapesAreSymmetric) {
  const FaceTemplate& t = default_template();
  for (const Morph& m : t.morphs) {
    const std::string twin = schema::mirror_blendshape_name(m.name);
    const Morph* other = t.find_morph(twin);
    ASSERT_NE(other, nullptr) << twin;
    for (int i = 0; i < t.vertex_count(); ++i) {
      const int j = *t.manifest.symmetry[i];
      ASSERT_EQ(other->deltas(i, 0), -m.deltas(j, 0)) << m.name << " vs " << twin << " at " << i;
      ASSERT_EQ(other->deltas(i, 1), m.deltas(j, 1)) << m.name << " vs " << twin << " at " << i;
      ASSERT_EQ(other->deltas(i, 2), m.deltas(j, 2)) << m.name << " vs " << twin << " at " << i;
    }
  }
  // A left shape acts on the face's left (+X).
  for (const char* au : {"AU1_L", "AU2_L", "AU4_L", "AU5_L", "AU6_L", "AU7_L", "AU12_L", "AU14_L", "AU15_L", "AU20_L", "AU45_L"}) {
    const Eigen::MatrixX3d d = delta(t, au);
    double left = 0, right = 0;
    for (int i = 0; i < t.vertex_count(); ++i) (t.neutral(i, 0) > 0 ? left : right) += d.row(i).norm();
    EXPECT_GT(left, 10 * right) << au;
  }
}

TEST(AutoBlendshapes, JawDropMovesTheChinDownAndOpensTheLips) {
  const FaceTemplate& t = default_template();
  const double L = eye_distance(t);
  for (const char* name : {"AU26", "AU27", "open_jaw"}) {
    const Eigen::MatrixX3d v = evaluate_shape(t, {{name, 1.0}}).value();
    EXPECT_LT(ib(t, v, 8).y() - ib(t, t.neutral, 8).y(), -0.12 * L) << name;
    const double gap0 = (ib(t, t.neutral, 62) - ib(t, t.neutral, 66)).norm();
    const double gap1 = ib(t, v, 62).y() - ib(t, v, 66).y();
    EXPECT_GT(gap1 - gap0, 0.12 * L) << name;
    EXPECT_EQ(ib(t, v, 27), ib(t, t.neutral, 27)) << name << " moves the nose";
  }
  const double open26 = ib(t, evaluate_shape(t, {{"AU26", 1.0}}).value(), 66).y();
  const double open27 = ib(t, evaluate_shape(t, {{"AU27", 1.0}}).value(), 66).y();
  EXPECT_LT(open27, open26);  // the mouth stretch opens wider
  // AU25 parts the lips without moving the chin.
  const Eigen::MatrixX3d d25 = delta(t, "AU25");
  EXPECT_GT(d25(t.manifest.ibug68[62], 1), 0.0);
  EXPECT_LT(d25(t.manifest.ibug68[66], 1), 0.0);
  EXPECT_EQ(d25.row(t.manifest.ibug68[8]).norm(), 0.0);
}

TEST(AutoBlendshapes, LipCornerPullerRaisesAndWidensItsOwnCornerOnly) {
  const FaceTemplate& t = default_template();
  const double L = eye_distance(t);
  const Eigen::MatrixX3d l = delta(t, "AU12_L"), r = delta(t, "AU12_R");
  const int left = t.manifest.ibug68[54], right = t.manifest.ibug68[48];
  EXPECT_GT(l(left, 1), 0.08 * L);  // up
  EXPECT_GT(l(left, 0), 0.05 * L);  // out, toward +X
  EXPECT_EQ(l.row(right).norm(), 0.0);
  EXPECT_GT(r(right, 1), 0.08 * L);
  EXPECT_LT(r(right, 0), -0.05 * L);
  EXPECT_EQ(r.row(left).norm(), 0.0);
  // The depressor pulls down, the stretcher sideways.
  EXPECT_LT(delta(t, "AU15_L")(left, 1), -0.05 * L);
  EXPECT_GT(delta(t, "AU20_L")(left, 0), 0.08 * L);
}

TEST(AutoBlendshapes, BlinkClosesTheLids) {
  const FaceTemplate& t = default_template();
  const std::set<int> rim = boundary_vertices(t);
  auto margin = [&](const char* g, const char* other) {
    std::vector<int> out;
    const auto& og = t.manifest.groups.at(other);
    for (int v : t.manifest.groups.at(g)) {
      if (rim.count(v) && std::find(og.begin(), og.end(), v) == og.end()) out.push_back(v);
    }
    return out;
  };
  struct Eye {
    const char* upper;
    const char* lower;
    const char* blink;
  };
  for (const Eye& e : {Eye{"left_upper_lid", "left_lower_lid", "AU45_L"}, Eye{"right_upper_lid", "right_lower_lid", "AU45_R"},
                       Eye{"left_upper_lid", "left_lower_lid", "AU43"}, Eye{"right_upper_lid", "right_lower_lid", "AU43"}}) {
    const std::vector<int> up = margin(e.upper, e.lower), low = margin(e.lower, e.upper);
    ASSERT_GE(up.size(), 3u);
    ASSERT_GE(low.size(), 3u);
    const Eigen::MatrixX3d v = evaluate_shape(t, {{e.blink, 1.0}}).value();
    std::vector<Eigen::Vector3d> low0, low1, up1;
    for (int i : low) low0.push_back(t.neutral.row(i).transpose()), low1.push_back(v.row(i).transpose());
    for (int i : up) up1.push_back(v.row(i).transpose());
    double open = 0;
    for (int i : up) open = std::max(open, distance_to_polyline(t.neutral.row(i).transpose(), low0));
    EXPECT_GT(open, 0.007) << e.blink << ": the eye is open at rest";
    for (std::size_t k = 0; k < up.size(); ++k) {
      EXPECT_LT(distance_to_polyline(up1[k], low1), 1e-4) << e.blink << ": upper lid vertex " << up[k] << " does not meet the lower lid";
    }
    for (std::size_t k = 0; k < low.size(); ++k) {
      EXPECT_LT(distance_to_polyline(low1[k], up1), 1e-4) << e.blink << ": lower lid vertex " << low[k] << " does not meet the upper lid";
    }
  }
  // One eye's blink leaves the other open.
  EXPECT_EQ(delta(t, "AU45_L").row(t.manifest.ibug68[37]).norm(), 0.0);
}

TEST(AutoBlendshapes, NoShapeFlipsATriangle) {
  const FaceTemplate& t = default_template();
  for (const auto& b : t.manifest.blendshapes) {
    EXPECT_EQ(flipped_triangles(t, evaluate_shape(t, {{b.name, 1.0}}).value()), 0) << b.name;
    if (b.group == BlendshapeGroup::kAnthropometric || b.group == BlendshapeGroup::kCaricature) {
      EXPECT_EQ(flipped_triangles(t, evaluate_shape(t, {{b.name, -1.0}}).value()), 0) << b.name << " at -1";
    }
  }
  // A full smile with open jaw and raised brows together.
  const Weights many = {{"AU12_L", 1}, {"AU12_R", 1}, {"AU6_L", 1}, {"AU6_R", 1}, {"AU26", 1}, {"AU1_L", 1}, {"AU2_R", 1}};
  EXPECT_EQ(flipped_triangles(t, evaluate_shape(t, many).value()), 0);
}

TEST(AutoBlendshapes, AnthropometricShapesChangeWhatTheyAreNamedFor) {
  const FaceTemplate& t = default_template();
  const double L = eye_distance(t);
  auto measure = [&](const std::string& name, auto f) { return f(evaluate_shape(t, {{name, 1.0}}).value()) - f(t.neutral); };
  auto width = [](const Eigen::MatrixX3d& v) { return v.col(0).maxCoeff() - v.col(0).minCoeff(); };
  auto height = [](const Eigen::MatrixX3d& v) { return v.col(1).maxCoeff() - v.col(1).minCoeff(); };
  auto dist = [&](int a, int b) { return [&t, a, b](const Eigen::MatrixX3d& v) { return (ib(t, v, a) - ib(t, v, b)).norm(); }; };
  auto y_of = [&](int k) { return [&t, k](const Eigen::MatrixX3d& v) { return ib(t, v, k).y(); }; };
  EXPECT_GT(measure("face_width", width), 0.05 * width(t.neutral));
  EXPECT_GT(measure("face_height", height), 0.05 * height(t.neutral));
  EXPECT_GT(measure("eye_size", dist(42, 45)), 0.1 * (ib(t, t.neutral, 45) - ib(t, t.neutral, 42)).norm());
  EXPECT_GT(measure("eye_spacing", dist(39, 42)), 0.08 * L);
  EXPECT_GT(measure("eye_height", y_of(45)), 0.03 * L);
  EXPECT_GT(measure("nose_width", dist(31, 35)), 0.06 * L);
  EXPECT_LT(measure("nose_length", y_of(33)), -0.03 * L);
  EXPECT_GT(measure("nose_bridge", [&](const Eigen::MatrixX3d& v) { return ib(t, v, 28).z(); }), 0.03 * L);
  EXPECT_GT(measure("mouth_width", dist(48, 54)), 0.1 * L);
  EXPECT_GT(measure("mouth_height", y_of(62)), 0.03 * L);
  EXPECT_GT(measure("lip_thickness", dist(51, 57)), 0.03 * L);
  EXPECT_GT(measure("jaw_width", dist(4, 12)), 0.06 * L);
  EXPECT_GT(measure("brow_height", y_of(24)), 0.03 * L);
  EXPECT_LT(measure("chin_length", y_of(8)), -0.03 * L);
  // The caricature exaggerates: the nose stands further out of the face.
  EXPECT_GT(measure("caricature", [&](const Eigen::MatrixX3d& v) { return ib(t, v, 30).z() - ib(t, v, 36).z(); }), 0.0);
}

TEST(AutoBlendshapes, TemplateWithOnlyGroupsGetsTheSameShapesDeterministically) {
  const FaceTemplate base = bare();
  ASSERT_TRUE(base.morphs.empty());
  const Result<FaceTemplate> a = generate_blendshapes(base);
  ASSERT_TRUE(a) << a.error().message();
  EXPECT_EQ(*a, default_template());
  EXPECT_EQ(*generate_blendshapes(base), *a);
  // Generating again on a full template keeps what is there (nothing is added twice).
  const Result<FaceTemplate> again = generate_blendshapes(*a);
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(*again, *a);
}

TEST(AutoBlendshapes, WorksWithoutSymmetryOrLandmarkMaps) {
  FaceTemplate base = bare();
  base.manifest.symmetry.clear();
  base.manifest.ibug68.clear();
  base.manifest.chin_anchor.reset();
  const Result<FaceTemplate> made = generate_blendshapes(base);
  ASSERT_TRUE(made) << made.error().message();
  const FaceTemplate& t = *made;
  const FaceTemplate& ref = default_template();
  EXPECT_EQ(t.manifest.blendshapes.size(), ref.manifest.blendshapes.size());
  const double L = eye_distance(ref);
  for (const auto& b : t.manifest.blendshapes) {
    const Eigen::MatrixX3d d = delta(t, b.name);
    const std::vector<char> inside = region_mask(t, b);
    for (int i = 0; i < t.vertex_count(); ++i) {
      if (!inside[i]) {
        ASSERT_EQ(d.row(i).norm(), 0.0) << b.name << " moves vertex " << i << " outside its region";
      }
    }
    EXPECT_GT(d.rowwise().norm().maxCoeff(), 0.02 * L) << b.name;
    EXPECT_EQ(flipped_triangles(t, t.neutral + d), 0) << b.name;
  }
  // Built side by side, the right shapes still mirror the left ones (the mesh is symmetric).
  for (const char* name : {"AU12", "AU4", "AU45"}) {
    const Eigen::MatrixX3d l = delta(t, std::string(name) + "_L"), r = delta(t, std::string(name) + "_R");
    double worst = 0;
    for (int i = 0; i < t.vertex_count(); ++i) {
      const int j = *ref.manifest.symmetry[i];
      worst = std::max(worst, (r.row(i) - Eigen::RowVector3d(-l(j, 0), l(j, 1), l(j, 2))).norm());
    }
    EXPECT_LT(worst, 0.05 * l.rowwise().norm().maxCoeff()) << name;
  }
  // The lip corner puller still finds the corners.
  const int left = ref.manifest.ibug68[54], right = ref.manifest.ibug68[48];
  EXPECT_GT(delta(t, "AU12_L")(left, 1), 0.05 * L);
  EXPECT_EQ(delta(t, "AU12_L").row(right).norm(), 0.0);
}

TEST(AutoBlendshapes, MagnitudesFollowTheTemplatesUnits) {
  FaceTemplate cm = bare();
  cm.neutral *= 100;
  cm.manifest.units = "cm";
  const Result<FaceTemplate> made = generate_blendshapes(cm);
  ASSERT_TRUE(made) << made.error().message();
  const FaceTemplate& m = default_template();
  for (const Morph& morph : m.morphs) {
    const Morph* other = made->find_morph(morph.name);
    ASSERT_NE(other, nullptr) << morph.name;
    EXPECT_LT((other->deltas / 100 - morph.deltas).cwiseAbs().maxCoeff(), 1e-9) << morph.name;
  }
}

TEST(AutoBlendshapes, OptionsChooseFamiliesAndExistingShapesStay) {
  FaceTemplate base = bare();
  const Result<FaceTemplate> only_id = generate_blendshapes(base, {.expressions = false, .faps = false, .caricature = false});
  ASSERT_TRUE(only_id) << only_id.error().message();
  EXPECT_EQ(count(*only_id, BlendshapeGroup::kExpression), 0);
  EXPECT_EQ(count(*only_id, BlendshapeGroup::kFap), 0);
  EXPECT_GE(count(*only_id, BlendshapeGroup::kAnthropometric), 12);
  // A shape the template already has is kept, not replaced...
  base.manifest.blendshapes.push_back({"AU26", BlendshapeGroup::kExpression, {"jaw"}, {}});
  Eigen::MatrixX3d mine = Eigen::MatrixX3d::Zero(base.vertex_count(), 3);
  mine(base.manifest.ibug68[8], 1) = -0.01;
  base.morphs.push_back({"AU26", mine});
  const Result<FaceTemplate> kept = generate_blendshapes(base);
  ASSERT_TRUE(kept) << kept.error().message();
  EXPECT_EQ(kept->find_morph("AU26")->deltas, mine);
  EXPECT_EQ(std::count_if(kept->manifest.blendshapes.begin(), kept->manifest.blendshapes.end(), [](const auto& b) { return b.name == "AU26"; }), 1);
  // ...unless asked.
  const Result<FaceTemplate> replaced = generate_blendshapes(base, {.keep_existing = false});
  ASSERT_TRUE(replaced) << replaced.error().message();
  EXPECT_EQ(replaced->find_morph("AU26")->deltas, default_template().find_morph("AU26")->deltas);
}

TEST(AutoBlendshapes, RefusesTemplatesItCannotShape) {
  {
    FaceTemplate t = bare();
    t.manifest.groups.erase("left_eye");
    const auto r = generate_blendshapes(t);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(r.error().field(), "groups.left_eye");
  }
  {
    FaceTemplate t = bare();  // mirrored in x without swapping the group names: the eyes are swapped
    t.neutral.col(0) *= -1;
    const auto r = generate_blendshapes(t);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field(), "groups.left_eye");
  }
  {
    FaceTemplate t = bare();
    t.triangles.resize(0, 3);
    t.uv_triangles.resize(0, 3);
    const auto r = generate_blendshapes(t);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field(), "triangles");
  }
  {
    const auto r = generate_blendshapes(bare(), {.caricature_smoothing = 0});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field(), "options.caricature_smoothing");
  }
  {
    FaceTemplate t = bare();
    t.manifest.vertex_count += 1;  // inconsistent: validate() refuses it
    EXPECT_FALSE(generate_blendshapes(t));
  }
}

}  // namespace
}  // namespace avateer::face
