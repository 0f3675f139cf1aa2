// The paper's Algorithm 2 (reconstruct_face.h): each step on a 4-vertex template with the
// expected numbers worked out by hand, and the Must: a frontal synthetic face reconstructs to the
// template, also when rolled in the image; a landmark higher in the image gets a larger y.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/reconstruct_face.h"

namespace avateer::face {
namespace {

// V0 = (-1, 0, 0.5), V1 = (1, 0, 0.5), V2 = (0, 1, 1), V3 = (0, -1, 0); chin anchor V3.
FaceTemplate tiny() {
  FaceTemplate t;
  t.manifest.id = "tiny";
  t.manifest.mesh_file = "tiny.glb";
  t.manifest.vertex_count = 4;
  t.manifest.chin_anchor = 3;
  t.neutral.resize(4, 3);
  t.neutral << -1, 0, 0.5, 1, 0, 0.5, 0, 1, 1, 0, -1, 0;
  return t;
}

constexpr int kW = 200, kH = 100;

Eigen::MatrixX2d points(std::initializer_list<std::pair<double, double>> xy) {
  Eigen::MatrixX2d m(static_cast<Eigen::Index>(xy.size()), 2);
  Eigen::Index i = 0;
  for (const auto& [x, y] : xy) m.row(i++) << x, y;
  return m;
}

void expect_near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tol) << "found\n" << a << "\nexpected\n" << b;
}

TEST(ReconstructFace, Step1TextureCoordinates) {
  // c = (x / 200, 1 - y / 100): (20, 10) -> (0.1, 0.9); (60, 10) -> (0.3, 0.9); (40, 20) -> (0.2, 0.8);
  // (40, 0) -> (0.2, 1.0).
  const Eigen::MatrixX2d c = texture_coordinates(points({{20, 10}, {60, 10}, {40, 20}, {40, 0}}), kW, kH);
  expect_near(c, points({{0.1, 0.9}, {0.3, 0.9}, {0.2, 0.8}, {0.2, 1.0}}), 1e-15);
}

TEST(ReconstructFace, FrontalTemplateShape) {
  // Neutral x in [-1, 1], y in [-1, 1]: mid (0, 0), extents 2 and 2; k = 0.5 * min(200/2, 100/2) = 25.
  // F = (100 + 25 X, 50 - 25 Y): V0 (75, 50), V1 (125, 50), V2 (100, 25), V3 (100, 75).
  const FaceTemplate t = tiny();
  const Eigen::MatrixX2d f = frontal_template_shape(t, kW, kH).value();
  expect_near(f, points({{75, 50}, {125, 50}, {100, 25}, {100, 75}}), 1e-12);
  // It is face::project with the identity pose and a weak camera of focal k, principal (100, 50).
  schema::Camera cam;
  cam.model = schema::CameraModel::kWeakPerspective;
  cam.focal_px = 25;
  cam.principal_px = {100, 50};
  expect_near(f, project(t.neutral, schema::Pose{}, cam).pixels, 1e-12);
}

TEST(ReconstructFace, Step2SimilarityByLeastSquares) {
  // Exact: (1,0)->(10,22), (-1,0)->(10,18), (0,1)->(8,20), (0,-1)->(12,20) is a turn by +90 degrees
  // (in the points' axes), scale 2, shift (10, 20): centred sums give a = sum p.q / sum |p|^2 = 0 / 4
  // and b = sum (p.x q.y - p.y q.x) / 4 = (2 + 2 + 2 + 2) / 4 = 2.
  const Eigen::MatrixX2d from = points({{1, 0}, {-1, 0}, {0, 1}, {0, -1}});
  numerics::Similarity2d s = numerics::fit_similarity_2d(from, points({{10, 22}, {10, 18}, {8, 20}, {12, 20}})).value();
  EXPECT_NEAR(s.a, 0, 1e-15);
  EXPECT_NEAR(s.b, 2, 1e-15);
  EXPECT_NEAR(s.t.x(), 10, 1e-15);
  EXPECT_NEAR(s.t.y(), 20, 1e-15);
  EXPECT_NEAR(s.scale(), 2, 1e-15);
  EXPECT_NEAR(s.angle(), M_PI / 2, 1e-15);
  // Not exact: to (2,0), (-2,0), (0,3), (0,-3): a = (2 + 2 + 3 + 3) / 4 = 2.5, b = 0, t = 0.
  s = numerics::fit_similarity_2d(from, points({{2, 0}, {-2, 0}, {0, 3}, {0, -3}})).value();
  EXPECT_NEAR(s.a, 2.5, 1e-15);
  EXPECT_NEAR(s.b, 0, 1e-15);
  EXPECT_NEAR(s.t.norm(), 0, 1e-15);
  // A fifth point of weight 0 changes nothing.
  Eigen::MatrixX2d from5(5, 2), to5(5, 2);
  from5 << from, Eigen::RowVector2d(5, 5);
  to5 << points({{10, 22}, {10, 18}, {8, 20}, {12, 20}}), Eigen::RowVector2d(100, -100);
  Eigen::VectorXd w(5);
  w << 1, 1, 1, 1, 0;
  s = numerics::fit_similarity_2d(from5, to5, w).value();
  EXPECT_NEAR(s.a, 0, 1e-13);
  EXPECT_NEAR(s.b, 2, 1e-13);
  expect_near(s.apply(from), points({{10, 22}, {10, 18}, {8, 20}, {12, 20}}), 1e-12);
  EXPECT_FALSE(numerics::fit_similarity_2d(points({{1, 1}, {1, 1}}), points({{0, 0}, {1, 1}})));  // no spread
}

TEST(ReconstructFace, Step3PseudoThreeDFlipsY) {
  // (x / 200 - 0.5, 0.5 - y / 100, z): (70, 50, 0.5) -> (-0.15, 0, 0.5); (100, 35, 1) -> (0, 0.15, 1).
  Eigen::VectorXd z(2);
  z << 0.5, 1;
  const Eigen::MatrixX3d p = pseudo_3d(points({{70, 50}, {100, 35}}), kW, kH, z);
  Eigen::MatrixX3d e(2, 3);
  e << -0.15, 0, 0.5, 0, 0.15, 1;
  expect_near(p, e, 1e-15);
}

TEST(ReconstructFace, Step4ScaleFactorsAreRatiosOfStandardDeviations) {
  // Neutral x = (-1, 1, 0, 0), y = (0, 0, 1, -1): both sd = sqrt(2 / 4) = sqrt(0.5).
  // Pseudo x = (-0.1, 0.3, 0.1, 0.1): mean 0.1, deviations (-0.2, 0.2, 0, 0), var 0.08 / 4 = 0.02,
  // factor sqrt(0.5 / 0.02) = 5. Pseudo y = (0, 0, 0.05, -0.05): var 0.005 / 4 = 0.00125,
  // factor sqrt(0.5 / 0.00125) = 20. z: 1.
  Eigen::MatrixX3d pseudo(4, 3);
  pseudo << -0.1, 0, 7, 0.3, 0, 7, 0.1, 0.05, 7, 0.1, -0.05, 7;
  const Eigen::Vector3d f = template_scale_factors(pseudo, tiny().neutral).value();
  EXPECT_NEAR(f.x(), 5, 1e-12);
  EXPECT_NEAR(f.y(), 20, 1e-12);
  EXPECT_EQ(f.z(), 1);
}

TEST(ReconstructFace, AllStepsByHandAndTheYFlip) {
  // Landmarks L0 (20,10), L1 (60,10), L2 (40,20), L3 (40,0): the template's top vertex V2 is seen
  // BELOW the chin vertex V3 in the image (larger y).
  // Step 2: centroid (40, 10), centred (-20,0), (20,0), (0,10), (0,-10); F centred (-25,0), (25,0),
  //   (0,-25), (0,25). sum p.q = 500 + 500 - 250 - 250 = 500, sum |p|^2 = 1000: a = 0.5; every
  //   cross term is 0: b = 0; t = (100, 50) - 0.5 (40, 10) = (80, 45).
  //   Aligned: (90, 50), (110, 50), (100, 55), (100, 45).
  // Step 3: (-0.05, 0, 0.5), (0.05, 0, 0.5), (0, -0.05, 1), (0, 0.05, 0).
  // Step 4: sd_x = sd_y = sqrt(2 * 0.0025 / 4) = sqrt(0.00125); factors sqrt(0.5 / 0.00125) = 20.
  //   Scaled: (-1, 0, 0.5), (1, 0, 0.5), (0, -1, 1), (0, 1, 0).
  // Step 5: V3 scaled (0, 1, 0) goes to the template's V3 (0, -1, 0): translation (0, -2, 0).
  //   Result: (-1, -2, 0.5), (1, -2, 0.5), (0, -3, 1), (0, -1, 0).
  const FaceTemplate t = tiny();
  const Eigen::MatrixX2d lm = points({{20, 10}, {60, 10}, {40, 20}, {40, 0}});
  const ReconstructedFace r = reconstruct_face(lm, kW, kH, t).value();
  EXPECT_NEAR(r.alignment.a, 0.5, 1e-15);
  EXPECT_NEAR(r.alignment.b, 0, 1e-15);
  EXPECT_NEAR(r.alignment.t.x(), 80, 1e-12);
  EXPECT_NEAR(r.alignment.t.y(), 45, 1e-12);
  expect_near(r.scale, Eigen::Vector3d(20, 20, 1), 1e-9);
  expect_near(r.translation, Eigen::Vector3d(0, -2, 0), 1e-9);
  Eigen::MatrixX3d e(4, 3);
  e << -1, -2, 0.5, 1, -2, 0.5, 0, -3, 1, 0, -1, 0;
  expect_near(r.vertices, e, 1e-9);
  expect_near(r.texcoords, texture_coordinates(lm, kW, kH), 0);
  // Decision (b): L3 is higher in the image (y 0 < 20) and gets the larger y (-1 > -3).
  EXPECT_GT(r.vertices(3, 1), r.vertices(2, 1));
  // Decision (d) with an attachment point (1, 2, 3): translation (1, 2, 3) - (0, 1, 0) = (1, 1, 3).
  ReconstructOptions o;
  o.anchor_position = Eigen::Vector3d(1, 2, 3);
  const ReconstructedFace a = reconstruct_face(lm, kW, kH, t, o).value();
  expect_near(a.translation, Eigen::Vector3d(1, 1, 3), 1e-9);
  expect_near(a.vertices.row(3), Eigen::RowVector3d(1, 2, 3), 1e-9);
  expect_near(a.vertices.row(0), Eigen::RowVector3d(0, 1, 3.5), 1e-9);
}

TEST(ReconstructFace, AspectIsTheTemplates) {
  // A wide face L0 (20,10), L1 (60,10), L2 (40,0), L3 (40,20): centred (-20,0), (20,0), (0,-10),
  // (0,10) against F's (-25,0), (25,0), (0,-25), (0,25): a = (500 + 500 + 250 + 250) / 1000 = 1.5,
  // b = 0, t = (100, 50) - 1.5 (40, 10) = (40, 35). Aligned (70,50), (130,50), (100,35), (100,65);
  // pseudo (-0.15,0), (0.15,0), (0,0.15), (0,-0.15): sd 0.15 / sqrt(2) in x and y, factors
  // sqrt(0.5) / (0.15 / sqrt(2)) = 1 / 0.15 = 20 / 3. Scaled: the neutral; translation 0.
  const FaceTemplate t = tiny();
  const ReconstructedFace r = reconstruct_face(points({{20, 10}, {60, 10}, {40, 0}, {40, 20}}), kW, kH, t).value();
  EXPECT_NEAR(r.alignment.a, 1.5, 1e-15);
  expect_near(r.alignment.t, Eigen::Vector2d(40, 35), 1e-12);
  expect_near(r.scale, Eigen::Vector3d(20.0 / 3, 20.0 / 3, 1), 1e-9);
  expect_near(r.translation, Eigen::Vector3d::Zero(), 1e-9);
  expect_near(r.vertices, t.neutral, 1e-9);
}

// A face-like template in metres: a 7 x 9 grid on an ellipsoidal cap with a nose; chin anchor the
// bottom-middle vertex.
FaceTemplate synthetic_face(bool flat) {
  FaceTemplate t;
  const int nx = 7, ny = 9, n = nx * ny;
  t.manifest.id = "synthetic";
  t.manifest.mesh_file = "synthetic.glb";
  t.manifest.vertex_count = n;
  t.manifest.chin_anchor = nx / 2;  // row 0 is the bottom (y = -0.09)
  t.neutral.resize(n, 3);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double x = -0.06 + 0.02 * i + 0.002 * std::sin(3.0 * j), y = -0.09 + 0.0225 * j;
      const double z =
          0.04 * std::max(0.0, 1 - (x / 0.08) * (x / 0.08) - (y / 0.11) * (y / 0.11)) + 0.025 * std::exp(-(x * x + y * y) / (2 * 0.015 * 0.015));
      t.neutral.row(j * nx + i) << x, y, flat ? 0.03 : z;
    }
  }
  return t;
}

schema::Camera weak_camera() {
  schema::Camera c;
  c.model = schema::CameraModel::kWeakPerspective;
  c.focal_px = 1800;
  c.principal_px = {320, 260};
  return c;
}

TEST(ReconstructFace, FrontalSyntheticFaceReconstructsToTheTemplate) {
  // Weak perspective, frontal pose: the landmarks are a similarity image of the neutral's (x, y), so
  // steps 2-4 undo it exactly and step 5 restores the position: the neutral, scale 1, to 1e-9.
  const FaceTemplate t = synthetic_face(false);
  schema::Pose frontal;
  frontal.translation = {0.01, 0.02, 0};
  const Eigen::MatrixX2d lm = project(t.neutral, frontal, weak_camera()).pixels;
  const ReconstructedFace r = reconstruct_face(lm, 640, 480, t).value();
  expect_near(r.vertices, t.neutral, 1e-9);
  // Pinhole, frontal, flat neutral (every z = 0.03): u = cx + f (x + tx) / (0.6 - 0.03), again a
  // similarity: exact.
  const FaceTemplate flat = synthetic_face(true);
  schema::Camera pin;
  pin.focal_px = 700;
  pin.principal_px = {319.5, 239.5};
  frontal.translation = {0.01, 0.02, -0.6};
  const ReconstructedFace f = reconstruct_face(project(flat.neutral, frontal, pin).pixels, 640, 480, flat).value();
  expect_near(f.vertices, flat.neutral, 1e-9);
  // Pinhole with depth, seen from 100 m (focal 1e5 px keeps the face ~100 px wide): a point at depth
  // Z moves off the similarity by a fraction (Z - Zc) / (d - Z) <= 0.065 / 99.9 of its distance to
  // the optical axis (<= 0.13 m), i.e. by delta <= 8.5e-5 m. Alignment, the two spreads and the
  // anchor each move the result by at most ~delta: 4 delta = 3.4e-4 m bounds the difference.
  pin.focal_px = 1e5;
  frontal.translation = {0.01, 0.02, -100};
  const ReconstructedFace d = reconstruct_face(project(t.neutral, frontal, pin).pixels, 640, 480, t).value();
  EXPECT_LT((d.vertices - t.neutral).cwiseAbs().maxCoeff(), 3.4e-4);
}

TEST(ReconstructFace, InPlaneRotationIsUndoneByTheAlignment) {
  const FaceTemplate t = synthetic_face(false);
  // A face rolled by 0.6 rad (a pose about the viewing axis), projected by a weak camera.
  schema::Pose rolled;
  rolled.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  rolled.scale = 0.8;
  const ReconstructedFace r = reconstruct_face(project(t.neutral, rolled, weak_camera()).pixels, 640, 480, t).value();
  expect_near(r.vertices, t.neutral, 1e-9);
  // The same landmarks turned by 35 degrees about (300, 200), scaled 0.7 and shifted in the image.
  schema::Pose frontal;
  const Eigen::MatrixX2d lm = project(t.neutral, frontal, weak_camera()).pixels;
  const double c = std::cos(35 * M_PI / 180), s = std::sin(35 * M_PI / 180);
  Eigen::Matrix2d turn;
  turn << c, -s, s, c;
  const Eigen::MatrixX2d moved =
      (((lm.rowwise() - Eigen::RowVector2d(300, 200)) * (0.7 * turn).transpose()).rowwise() + Eigen::RowVector2d(315, 190));
  const ReconstructedFace a = reconstruct_face(lm, 640, 480, t).value();
  const ReconstructedFace b = reconstruct_face(moved, 640, 480, t).value();
  expect_near(b.vertices, a.vertices, 1e-9);
  expect_near(b.vertices, t.neutral, 1e-9);
  expect_near(b.texcoords, texture_coordinates(moved, 640, 480), 0);  // from the landmarks as given
}

TEST(ReconstructFace, HigherInTheImageIsLargerY) {
  // A frontal face: for every pair of landmarks, the one higher in the image (smaller y) gets the
  // larger reconstructed y.
  const FaceTemplate t = synthetic_face(false);
  schema::Pose frontal;
  const Eigen::MatrixX2d lm = project(t.neutral, frontal, weak_camera()).pixels;
  const ReconstructedFace r = reconstruct_face(lm, 640, 480, t).value();
  int pairs = 0;
  for (int i = 0; i < t.vertex_count(); ++i) {
    for (int j = 0; j < t.vertex_count(); ++j) {
      if (lm(i, 1) < lm(j, 1) - 1e-6) {
        EXPECT_GT(r.vertices(i, 1), r.vertices(j, 1)) << i << " " << j;
        ++pairs;
      }
    }
  }
  EXPECT_GT(pairs, 1000);
}

TEST(ReconstructFace, MalformedInputIsRefusedNamingTheField) {
  const FaceTemplate t = tiny();
  const Eigen::MatrixX2d lm = points({{20, 10}, {60, 10}, {40, 20}, {40, 0}});
  auto field = [](const Result<ReconstructedFace>& r) { return r ? std::string("<ok>") : r.error().field(); };
  EXPECT_EQ(field(reconstruct_face(lm.topRows(3), kW, kH, t)), "landmarks");
  Eigen::MatrixX2d nan = lm;
  nan(2, 0) = std::nan("");
  EXPECT_EQ(field(reconstruct_face(nan, kW, kH, t)), "landmarks[2]");
  EXPECT_EQ(field(reconstruct_face(lm, 0, kH, t)), "width");
  EXPECT_EQ(field(reconstruct_face(lm, kW, -1, t)), "height");
  FaceTemplate no_anchor = t;
  no_anchor.manifest.chin_anchor.reset();
  EXPECT_EQ(field(reconstruct_face(lm, kW, kH, no_anchor)), "manifest.chin_anchor");
  ReconstructOptions o;
  o.alignment_weights = Eigen::VectorXd::Ones(3);
  EXPECT_EQ(field(reconstruct_face(lm, kW, kH, t, o)), "options.alignment_weights");
  o.alignment_weights = -Eigen::VectorXd::Ones(4);
  EXPECT_EQ(field(reconstruct_face(lm, kW, kH, t, o)), "options.alignment_weights");
  EXPECT_EQ(field(reconstruct_face(points({{5, 5}, {5, 5}, {5, 5}, {5, 5}}), kW, kH, t)), "landmarks");
  FaceTemplate flat = t;
  flat.neutral.col(1).setZero();
  EXPECT_EQ(field(reconstruct_face(lm, kW, kH, flat)), "neutral");
}

}  // namespace
}  // namespace avateer::face
