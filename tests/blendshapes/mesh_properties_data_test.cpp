// The template properties of issue 3, over every face mesh we have:
//   - the generated default template;
//   - MediaPipe's canonical face (../shared/data/templates/mediapipe_canonical/canonical_face_model.obj)
//     with the shipped manifest and the generated blendshape set;
//   - RobotExpressive's head (../shared/data/avatars/RobotExpressive.glb, node Head_4), with its
//     own three morph targets and a derived manifest.
// For each: zero weights give the neutral; every shape moves only inside its declared region;
// flip(flip(face)) == face; the symmetry map pairs >= 99% of the vertices with a residual under
// 1% of the face width; projection equals cv::projectPoints to 1e-6 px; and the flip means what it
// says: posing the flipped state gives the flipped landmarks. Data meshes skip (naming the path) when ../shared/data is absent.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>
#include <set>

#include "avateer/blendshapes/auto_blendshapes.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/flip.h"
#include "avateer/blendshapes/posing.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/symmetry.h"
#include "avateer/blendshapes/template_io.h"
#include "testing.h"

namespace avateer::face {
namespace {

enum class Mesh { kDefault, kMediapipe, kRobot };

// The annotation of a posed face: its landmarks and visibility, and the state that posed it.
schema::AnnotatedFace annotated(const PosedFace& posed, const FaceState& state) {
  schema::AnnotatedFace face;
  face.landmarks = posed.landmarks;
  face.visible = posed.visible;
  face.pose = state.pose;
  face.camera = state.camera;
  face.weights = state.weights;
  face.offsets = state.offsets;
  return face;
}

std::string mesh_name(const ::testing::TestParamInfo<Mesh>& info) {
  switch (info.param) {
    case Mesh::kDefault: return "DefaultTemplate";
    case Mesh::kMediapipe: return "MediapipeCanonical";
    case Mesh::kRobot: return "RobotExpressiveHead";
  }
  return "unknown";
}

class MeshProperties : public ::testing::TestWithParam<Mesh> {
 protected:
  void SetUp() override {
    switch (GetParam()) {
      case Mesh::kDefault: t_ = generate_default_template(); break;
      case Mesh::kMediapipe: {
        AVATEER_REQUIRE_DATA(obj, "templates/mediapipe_canonical/canonical_face_model.obj");
        LoadOptions o;
        o.mesh = obj;
        auto loaded = load_template(testing::source_root() / "blendshapes/templates/mediapipe_canonical.manifest.json", o);
        ASSERT_TRUE(loaded) << loaded.error().message();
        auto shaped = generate_blendshapes(*loaded);
        ASSERT_TRUE(shaped) << shaped.error().message();
        t_ = std::move(shaped).value();
        break;
      }
      case Mesh::kRobot: {
        AVATEER_REQUIRE_DATA(glb, "avatars/RobotExpressive.glb");
        LoadOptions o;
        o.node_name = "Head_4";
        auto loaded = load_template(glb, o);
        ASSERT_TRUE(loaded) << loaded.error().message();
        t_ = std::move(loaded).value();
        break;
      }
    }
    ASSERT_TRUE(validate(t_));
    ASSERT_FALSE(t_.manifest.blendshapes.empty());
    const Eigen::Vector3d extent = t_.neutral.colwise().maxCoeff() - t_.neutral.colwise().minCoeff();
    size_ = extent.maxCoeff();
  }

  // A pose that looks at the face from `depth` face sizes away, turned a little.
  schema::Pose some_pose(std::mt19937& rng) const {
    std::uniform_real_distribution<double> u(-1, 1);
    schema::Pose p;
    p.rotation = Eigen::AngleAxisd(0.35 * u(rng), Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.2 * u(rng), Eigen::Vector3d::UnitX()) *
                 Eigen::AngleAxisd(0.15 * u(rng), Eigen::Vector3d::UnitZ());
    p.scale = 1.0 + 0.1 * u(rng);
    p.translation = Eigen::Vector3d(0.1 * size_ * u(rng), 0.1 * size_ * u(rng), -4.0 * size_ * (1.0 + 0.2 * u(rng)));
    return p;
  }

  schema::Camera camera() const {
    schema::Camera c;
    c.model = schema::CameraModel::kPinhole;
    c.focal_px = 1000;
    c.principal_px = {kWidth / 2.0 - 0.5, kHeight / 2.0 - 0.5};
    return c;
  }

  // Random weights over every manifest shape, inside [0, 1]; combinations included.
  Weights some_weights(std::mt19937& rng) const {
    std::uniform_real_distribution<double> u(0, 1);
    Weights w;
    for (const auto& b : t_.manifest.blendshapes) w[b.name] = 0.3 * u(rng);
    return w;
  }

  std::vector<int> region(const schema::BlendshapeInfo& b) const {
    std::set<int> in;
    for (const std::string& g : b.region) {
      const auto it = t_.manifest.groups.find(g);
      EXPECT_NE(it, t_.manifest.groups.end()) << b.name << " names region group " << g << ", which the manifest lacks";
      if (it != t_.manifest.groups.end()) in.insert(it->second.begin(), it->second.end());
    }
    return {in.begin(), in.end()};
  }

  static constexpr int kWidth = 1280;
  static constexpr int kHeight = 960;
  FaceTemplate t_;
  double size_ = 1;
};

TEST_P(MeshProperties, ZeroWeightsGiveTheNeutral) {
  auto none = evaluate_shape(t_, {});
  ASSERT_TRUE(none) << none.error().message();
  EXPECT_EQ(*none, t_.neutral);
  Weights zeros;
  for (const auto& b : t_.manifest.blendshapes) zeros[b.name] = 0.0;
  auto zero = evaluate_shape(t_, zeros);
  ASSERT_TRUE(zero) << zero.error().message();
  EXPECT_EQ(*zero, t_.neutral) << "every one of the " << zeros.size() << " shapes at weight 0";
}

TEST_P(MeshProperties, EachShapeMovesOnlyInsideItsRegion) {
  int moving = 0;
  for (const auto& b : t_.manifest.blendshapes) {
    SCOPED_TRACE(b.name);
    ASSERT_FALSE(b.region.empty()) << "every shape declares its region";
    auto shaped = evaluate_shape(t_, {{b.name, 1.0}});
    ASSERT_TRUE(shaped) << shaped.error().message();
    const Eigen::VectorXd moved = (*shaped - t_.neutral).rowwise().norm();
    std::vector<bool> inside(t_.vertex_count(), false);
    for (int i : region(b)) inside[i] = true;
    double outside_max = 0, inside_max = 0;
    for (int i = 0; i < t_.vertex_count(); ++i) (inside[i] ? inside_max : outside_max) = std::max(inside[i] ? inside_max : outside_max, moved(i));
    EXPECT_EQ(outside_max, 0.0) << "moves a vertex outside its region " << ::testing::PrintToString(b.region);
    if (inside_max > 1e-6 * size_) ++moving;
  }
  EXPECT_GE(moving, static_cast<int>(t_.manifest.blendshapes.size()) - 1) << "shapes that move at all";
}

TEST_P(MeshProperties, SymmetryPairsNearlyEveryVertex) {
  auto s = compute_symmetry(t_.neutral, t_.triangles);
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_GE(s->paired_ratio, 0.99) << s->unmatched.size() << " unmatched";
  EXPECT_LT(s->residual, 0.01);
  EXPECT_GT(std::abs(s->plane_normal.x()), 0.99) << "the mirror plane is x = const: " << s->plane_normal.transpose();
  // The map the template carries is a complete involution.
  auto map = flip_map(t_.manifest.symmetry);
  ASSERT_TRUE(map) << map.error().message();
  std::printf("[properties] %s: %d vertices, %zu shapes, paired %.4f, residual %.2e of face width\n", t_.manifest.id.c_str(), t_.vertex_count(),
              t_.manifest.blendshapes.size(), s->paired_ratio, s->residual);
}

TEST_P(MeshProperties, ProjectionEqualsOpenCvProjectPoints) {
  std::mt19937 rng(7);
  double worst = 0;
  for (int trial = 0; trial < 10; ++trial) {
    FaceState state;
    state.pose = some_pose(rng);
    state.camera = camera();
    state.weights = some_weights(rng);
    auto posed = pose_face(t_, state);
    ASSERT_TRUE(posed) << posed.error().message();

    // OpenCV's camera: x right, y down, z forward = ours with y and z negated, scale folded in.
    const Eigen::Matrix3d f = Eigen::Vector3d(1, -1, -1).asDiagonal();
    cv::Mat r_mat, rvec, tvec;
    cv::eigen2cv(Eigen::Matrix3d(f * state.pose.rotation.toRotationMatrix()), r_mat);
    cv::Rodrigues(r_mat, rvec);
    cv::eigen2cv(Eigen::Vector3d(f * state.pose.translation), tvec);
    std::vector<cv::Point3d> obj;
    for (int i = 0; i < t_.vertex_count(); ++i) {
      const Eigen::Vector3d p = posed->shape.row(i).transpose() * state.pose.scale;
      obj.emplace_back(p.x(), p.y(), p.z());
    }
    const cv::Matx33d k(state.camera.focal_px, 0, state.camera.principal_px.x(), 0, state.camera.focal_px, state.camera.principal_px.y(), 0, 0, 1);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, rvec, tvec, k, cv::noArray(), img);
    for (int i = 0; i < t_.vertex_count(); ++i) {
      worst = std::max(worst, (posed->landmarks.row(i) - Eigen::RowVector2d(img[i].x, img[i].y)).norm());
    }
  }
  EXPECT_LT(worst, 1e-6) << "pixels";
}

TEST_P(MeshProperties, FlipTwiceIsTheIdentity) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    FaceState state;
    state.pose = some_pose(rng);
    state.camera = camera();
    state.weights = some_weights(rng);
    std::uniform_int_distribution<int> vertex(0, t_.vertex_count() - 1);
    std::set<int> edited;
    for (int k = 0; k < 10; ++k) edited.insert(vertex(rng));
    for (int v : edited) state.offsets.push_back({v, Eigen::Vector3d(0.01, -0.02, 0.005) * size_});
    auto posed = pose_face(t_, state);
    ASSERT_TRUE(posed) << posed.error().message();
    const schema::AnnotatedFace face = annotated(*posed, state);
    auto once = flip_face(face, t_.manifest.symmetry, kWidth, {"a.avateer.json", 0});
    ASSERT_TRUE(once) << once.error().message();
    EXPECT_FALSE(once->landmarks.isApprox(face.landmarks)) << "a flip changes the face";
    auto twice = flip_face(*once, t_.manifest.symmetry, kWidth, {"a_flip.avateer.json", 0});
    ASSERT_TRUE(twice) << twice.error().message();
    EXPECT_LT((twice->landmarks - face.landmarks).cwiseAbs().maxCoeff(), 1e-9) << "pixels";
    twice->landmarks = face.landmarks;  // the only rounding (W - 1 - x twice); all else exact
    twice->camera.principal_px = face.camera.principal_px;
    EXPECT_TRUE(*twice == face);
  }
}

// Posing the flipped state (pose, camera, weights, offsets) gives the flipped landmarks: the
// template and its _L / _R shapes are mirror images of each other.
TEST_P(MeshProperties, FlippedStatePosesToTheFlippedLandmarks) {
  std::mt19937 rng(5);
  FaceState state;
  state.pose = some_pose(rng);
  state.camera = camera();
  state.weights = some_weights(rng);
  state.offsets = {{t_.manifest.chin_anchor.value_or(0), Eigen::Vector3d(0.01, 0, 0) * size_}};
  auto posed = pose_face(t_, state);
  ASSERT_TRUE(posed) << posed.error().message();
  const schema::AnnotatedFace face = annotated(*posed, state);
  auto flipped = flip_face(face, t_.manifest.symmetry, kWidth, {"a.avateer.json", 0});
  ASSERT_TRUE(flipped) << flipped.error().message();
  FaceState mirrored{flipped->pose, flipped->camera, flipped->weights, flipped->offsets};
  auto reposed = pose_face(t_, mirrored);
  ASSERT_TRUE(reposed) << reposed.error().message();
  const double worst = (reposed->landmarks - flipped->landmarks).rowwise().norm().maxCoeff();
  const double face_px = (posed->landmarks.colwise().maxCoeff() - posed->landmarks.colwise().minCoeff()).maxCoeff();
  // The default template is exactly symmetric by construction, MediaPipe's mesh and its generated
  // shapes to within their numbers. RobotExpressive's morphs are its artist's: measured 0.7% of
  // the face's width apart from their own mirror images (Angry, Surprised, Sad are not exact).
  const double tolerance = GetParam() == Mesh::kDefault ? 1e-9 : GetParam() == Mesh::kMediapipe ? 2e-3 : 1e-2;
  EXPECT_LT(worst, tolerance * face_px) << "pixels, face " << face_px << " px wide";
  int agree = 0;
  for (int i = 0; i < t_.vertex_count(); ++i) agree += reposed->visible[i] == flipped->visible[i];
  EXPECT_GE(agree, 0.99 * t_.vertex_count()) << "visibility of the mirrored pose matches the flipped flags";
}

INSTANTIATE_TEST_SUITE_P(EveryMesh, MeshProperties, ::testing::Values(Mesh::kDefault, Mesh::kMediapipe, Mesh::kRobot), mesh_name);

// MediaPipe's canonical face: 468 vertices in the file's order, a symmetry map, the generated
// shape set, saved as GLB and loaded back identical.
TEST(MediapipeTemplate, GetsShapesSavesAsGlbAndLoadsBackIdentical) {
  AVATEER_REQUIRE_DATA(obj, "templates/mediapipe_canonical/canonical_face_model.obj");
  LoadOptions o;
  o.mesh = obj;
  auto loaded = load_template(testing::source_root() / "blendshapes/templates/mediapipe_canonical.manifest.json", o);
  ASSERT_TRUE(loaded) << loaded.error().message();
  ASSERT_EQ(loaded->vertex_count(), 468);
  auto plain = load_obj_template(obj);
  ASSERT_TRUE(plain) << plain.error().message();
  EXPECT_EQ(loaded->neutral, plain->neutral) << "the file's vertex order, untouched";
  ASSERT_EQ(loaded->manifest.symmetry.size(), 468u);
  int paired = 0;
  for (const auto& m : loaded->manifest.symmetry) paired += m.has_value();
  EXPECT_EQ(paired, 468);

  auto shaped = generate_blendshapes(*loaded);
  ASSERT_TRUE(shaped) << shaped.error().message();
  std::map<schema::BlendshapeGroup, int> by_group;
  for (const auto& b : shaped->manifest.blendshapes) ++by_group[b.group];
  EXPECT_GE(by_group[schema::BlendshapeGroup::kAnthropometric], 12);
  EXPECT_GE(by_group[schema::BlendshapeGroup::kExpression], 20);
  EXPECT_GE(by_group[schema::BlendshapeGroup::kFap], 1);
  EXPECT_EQ(by_group[schema::BlendshapeGroup::kCaricature], 1);
  EXPECT_EQ(shaped->neutral, loaded->neutral);

  testing::ScratchDir dir;
  const auto glb = dir.path() / "mediapipe.glb";
  const Status saved = save_template(*shaped, glb);
  ASSERT_TRUE(saved) << saved.error().message();
  auto back = load_template(glb);
  ASSERT_TRUE(back) << back.error().message();
  auto expected = saved_form(*shaped, glb);
  ASSERT_TRUE(expected) << expected.error().message();
  EXPECT_TRUE(*back == *expected);
  EXPECT_EQ(back->vertex_count(), 468);
  EXPECT_EQ(back->manifest.symmetry, shaped->manifest.symmetry);
  EXPECT_EQ(back->manifest.ibug68, shaped->manifest.ibug68);
  // saved_form only rounds numbers to float: the mesh is the same to float precision.
  EXPECT_LT((back->neutral - shaped->neutral).cwiseAbs().maxCoeff(), 1e-5);
  ASSERT_EQ(back->morphs.size(), shaped->morphs.size());
  for (std::size_t k = 0; k < back->morphs.size(); ++k) {
    EXPECT_EQ(back->morphs[k].name, shaped->morphs[k].name);
    EXPECT_LT((back->morphs[k].deltas - shaped->morphs[k].deltas).cwiseAbs().maxCoeff(), 1e-5);
  }
}

}  // namespace
}  // namespace avateer::face
