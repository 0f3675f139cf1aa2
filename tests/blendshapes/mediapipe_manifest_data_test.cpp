// MediaPipe's canonical face (../shared/data/templates/mediapipe_canonical/canonical_face_model.obj)
// with the manifest the repository ships (blendshapes/templates/mediapipe_canonical.manifest.json):
// the mesh loads in file order, its facts hold (centimetres, +Y up, facing +Z, the face's left at
// +X, one texture coordinate per vertex), the semantic groups lie where their names say, and the
// 68-point map matches the mean of the 21 annotated faces of ../shared/data/faces68.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "avateer/blendshapes/semantic_groups.h"
#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/numerics/similarity_2d.h"
#include "testing.h"

namespace avateer::face {
namespace {

constexpr const char* kObj = "templates/mediapipe_canonical/canonical_face_model.obj";

std::filesystem::path manifest_path() { return testing::source_root() / "blendshapes" / "templates" / "mediapipe_canonical.manifest.json"; }

FaceTemplate load_mediapipe(const std::filesystem::path& obj) {
  LoadOptions o;
  o.mesh = obj;
  auto t = load_template(manifest_path(), o);
  EXPECT_TRUE(t) << t.error().message();
  return t ? *t : FaceTemplate{};
}

// The i-th "v" line of the file, read here without the OBJ reader.
Eigen::RowVector3d vertex_line(const std::filesystem::path& obj, int index) {
  std::ifstream in(obj);
  std::string line;
  int k = 0;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    if (k++ == index) {
      std::istringstream s(line.substr(2));
      double x, y, z;
      s >> x >> y >> z;
      return {x, y, z};
    }
  }
  return Eigen::RowVector3d::Constant(std::nan(""));
}

// The mirror partner of each vertex (the mesh is exactly symmetric about x = 0), found here by
// brute force, independently of symmetry.h.
std::vector<int> mirror_partners(const Eigen::MatrixX3d& v) {
  std::vector<int> m(static_cast<std::size_t>(v.rows()));
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    const Eigen::RowVector3d r(-v(i, 0), v(i, 1), v(i, 2));
    Eigen::Index best = 0;
    (v.rowwise() - r).rowwise().squaredNorm().minCoeff(&best);
    m[static_cast<std::size_t>(i)] = static_cast<int>(best);
  }
  return m;
}

Eigen::RowVector3d group_mean(const FaceTemplate& t, const std::string& g) {
  Eigen::RowVector3d s = Eigen::RowVector3d::Zero();
  const auto& idx = t.manifest.groups.at(g);
  for (int i : idx) s += t.neutral.row(i);
  return s / double(idx.size());
}

TEST(MediapipeManifest, LoadsInFileOrderWithTheMeshFacts) {
  AVATEER_REQUIRE_DATA(obj, kObj);
  const FaceTemplate t = load_mediapipe(obj);
  ASSERT_EQ(t.vertex_count(), 468);
  EXPECT_EQ(t.triangles.rows(), 898);
  EXPECT_TRUE(validate(t));
  EXPECT_EQ(t.manifest.id, "mediapipe-canonical");
  EXPECT_EQ(t.manifest.mesh_file, "canonical_face_model.obj");
  for (int i : {0, 1, 467}) EXPECT_EQ(t.neutral.row(i), vertex_line(obj, i)) << "vertex " << i;

  // Units: centimetres (forehead top 10 to chin 152 is 17.7; outer eye corners 8.9 apart).
  EXPECT_EQ(t.manifest.units, "cm");
  const double height = t.neutral(10, 1) - t.neutral(152, 1);
  EXPECT_GT(height, 15);
  EXPECT_LT(height, 20);
  const double eyes = (t.neutral.row(33) - t.neutral.row(263)).norm();
  EXPECT_GT(eyes, 8);
  EXPECT_LT(eyes, 10);
  // +Y up, facing +Z (the nose tip 4 is the most forward vertex), the face's own left at +X
  // (MediaPipe's left eye outer corner 263; its right one, 33, is the one on the image's left).
  Eigen::Index top, bottom, front;
  t.neutral.col(1).maxCoeff(&top);
  t.neutral.col(1).minCoeff(&bottom);
  t.neutral.col(2).maxCoeff(&front);
  EXPECT_EQ(top, 10);
  EXPECT_EQ(bottom, 152);
  EXPECT_EQ(front, 4);
  EXPECT_GT(t.neutral(263, 0), 0);
  EXPECT_LT(t.neutral(33, 0), 0);
  // Front faces counter-clockwise seen from +Z: all but the few side triangles turn to +Z.
  int toward = 0;
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    const Eigen::Vector3d a = t.neutral.row(t.triangles(f, 0)), b = t.neutral.row(t.triangles(f, 1)), c = t.neutral.row(t.triangles(f, 2));
    if ((b - a).cross(c - a).z() > 0) ++toward;
  }
  EXPECT_GE(toward, 880) << toward << " of 898";

  // Texture coordinates: numbered apart from the vertices, one per vertex (no seam).
  ASSERT_EQ(t.uvs.rows(), 468);
  ASSERT_EQ(t.uv_triangles.rows(), 898);
  int differing = 0;
  std::vector<std::set<int>> uv_of(468);
  for (Eigen::Index f = 0; f < 898; ++f) {
    for (int c = 0; c < 3; ++c) {
      differing += t.uv_triangles(f, c) != t.triangles(f, c);
      uv_of[static_cast<std::size_t>(t.triangles(f, c))].insert(t.uv_triangles(f, c));
    }
  }
  int single = 0, seams = 0;
  for (const auto& s : uv_of) {
    single += s.size() == 1;
    seams += s.size() > 1;
  }
  EXPECT_GT(differing, 2000) << "UV indices differ from vertex indices";
  EXPECT_EQ(single, 468);
  EXPECT_EQ(seams, 0);
  auto per_vertex = per_vertex_uvs(t);
  ASSERT_TRUE(per_vertex) << per_vertex.error().message();
  // The nose tip maps to the middle of the texture, the forehead near its top (v up).
  EXPECT_NEAR((*per_vertex)(4, 0), 0.5, 0.01);
  EXPECT_GT((*per_vertex)(10, 1), 0.8);
  std::cout << "MediaPipe canonical: " << single << " of 468 vertices have a single UV, " << seams << " have two or more (seams); " << differing
            << " of 2694 corners index a UV other than their vertex\n";

  // The symmetry map is computed at load (the shipped manifest has none).
  ASSERT_EQ(t.manifest.symmetry.size(), 468u);
  EXPECT_EQ(t.manifest.symmetry[33], 263);
  EXPECT_EQ(t.manifest.symmetry[61], 291);
  EXPECT_EQ(t.manifest.symmetry[1], 1);
  EXPECT_EQ(t.manifest.chin_anchor, 152);
}

TEST(MediapipeManifest, GroupsLieWhereTheirNamesSay) {
  AVATEER_REQUIRE_DATA(obj, kObj);
  const FaceTemplate t = load_mediapipe(obj);
  ASSERT_EQ(t.vertex_count(), 468);
  const auto& g = t.manifest.groups;
  for (std::string_view name : groups::kRequired) {
    ASSERT_TRUE(g.count(std::string(name))) << name;
    EXPECT_FALSE(g.at(std::string(name)).empty()) << name;
  }
  EXPECT_EQ(g.at("face").size(), 468u);
  EXPECT_TRUE(t.manifest.blendshapes.empty());

  // Left is the face's own left, +X; each left group is the mirror image of its right twin.
  const std::vector<int> mirror = mirror_partners(t.neutral);
  for (const auto& [name, indices] : g) {
    if (name.rfind("left_", 0) != 0) continue;
    const std::string twin = "right_" + name.substr(5);
    ASSERT_TRUE(g.count(twin)) << twin;
    std::set<int> mirrored;
    for (int i : g.at(twin)) mirrored.insert(mirror[static_cast<std::size_t>(i)]);
    EXPECT_EQ(std::set<int>(indices.begin(), indices.end()), mirrored) << name;
    for (int i : indices) EXPECT_GT(t.neutral(i, 0), 0) << name << " vertex " << i;
    EXPECT_LT(group_mean(t, twin).x(), 0) << twin;
  }
  // The midline groups are their own mirror images.
  for (const char* name : {"face", "forehead", "nose", "upper_lip", "lower_lip", "mouth", "jaw", "chin"}) {
    std::set<int> self(g.at(name).begin(), g.at(name).end()), mirrored;
    for (int i : self) mirrored.insert(mirror[static_cast<std::size_t>(i)]);
    EXPECT_EQ(self, mirrored) << name;
  }

  auto y = [&](const char* name) { return group_mean(t, name).y(); };
  EXPECT_GT(group_mean(t, "left_eye").x(), 0);
  EXPECT_GT(y("left_eye"), y("nose"));
  EXPECT_GT(y("right_eye"), y("nose"));
  EXPECT_GT(y("left_brow"), y("left_eye"));
  EXPECT_GT(y("left_upper_lid"), y("left_lower_lid"));
  EXPECT_GT(y("right_upper_lid"), y("right_lower_lid"));
  EXPECT_LT(y("mouth"), y("nose"));
  EXPECT_GT(y("upper_lip"), y("lower_lip"));
  EXPECT_LT(y("left_cheek"), y("left_eye"));
  EXPECT_GT(y("left_cheek"), y("jaw"));
  EXPECT_GT(std::abs(group_mean(t, "left_cheek").x()), std::abs(group_mean(t, "nose").x()) + 3);
  for (const auto& [name, indices] : g) {
    if (name != "chin") {
      EXPECT_LT(y("chin"), y(name.c_str())) << "chin lowest, below " << name;
    }
    if (name != "forehead") {
      EXPECT_GT(y("forehead"), y(name.c_str())) << "forehead highest, above " << name;
    }
  }
  // Containment the generator relies on.
  const std::set<int> mouth(g.at("mouth").begin(), g.at("mouth").end()), jaw(g.at("jaw").begin(), g.at("jaw").end());
  for (int i : g.at("upper_lip")) EXPECT_TRUE(mouth.count(i)) << "upper_lip vertex " << i << " in mouth";
  for (int i : g.at("lower_lip")) EXPECT_TRUE(mouth.count(i) && jaw.count(i)) << "lower_lip vertex " << i;
  for (int i : g.at("chin")) EXPECT_TRUE(jaw.count(i)) << "chin vertex " << i << " in jaw";
  for (const char* side : {"left", "right"}) {
    const std::string s(side);
    const std::set<int> eye(g.at(s + "_eye").begin(), g.at(s + "_eye").end());
    for (const char* lid : {"_upper_lid", "_lower_lid"}) {
      for (int i : g.at(s + lid)) EXPECT_TRUE(eye.count(i)) << s + lid << " vertex " << i;
    }
  }
}

// The 68 iBUG points of the template seen from the front (x right, y down: image axes).
Eigen::MatrixX2d frontal_ibug(const FaceTemplate& t) {
  Eigen::MatrixX2d p(68, 2);
  for (int k = 0; k < 68; ++k) p.row(k) << t.neutral(t.manifest.ibug68[k], 0), -t.neutral(t.manifest.ibug68[k], 1);
  return p;
}

// The iBUG point that mirrors point k (0-based 300-W order).
int ibug_mirror(int k) {
  static const int kMirror[68] = {16, 15, 14, 13, 12, 11, 10, 9,  8,  7,  6,  5,  4,  3,  2,  1,  0,  26, 25, 24, 23, 22, 21,
                                  20, 19, 18, 17, 27, 28, 29, 30, 35, 34, 33, 32, 31, 45, 44, 43, 42, 47, 46, 39, 38, 37, 36,
                                  41, 40, 54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65};
  return kMirror[k];
}

TEST(MediapipeManifest, Ibug68MatchesTheMeanAnnotatedFace) {
  AVATEER_REQUIRE_DATA(obj, kObj);
  AVATEER_REQUIRE_DATA(faces, "faces68");
  const FaceTemplate t = load_mediapipe(obj);
  ASSERT_EQ(t.manifest.ibug68.size(), 68u);
  const std::vector<int> mirror = mirror_partners(t.neutral);
  for (int k = 0; k < 68; ++k) {
    const int v = t.manifest.ibug68[k];
    EXPECT_EQ(mirror[static_cast<std::size_t>(v)], t.manifest.ibug68[ibug_mirror(k)]) << "iBUG " << k << " and its mirror";
    if (ibug_mirror(k) == k) {
      EXPECT_EQ(t.neutral(v, 0), 0) << "iBUG " << k << " is on the midline";
    } else {
      // The subject's right (iBUG 0-7, 17-21, 31-32, 36-41, ...) is -X.
      const bool right = k < 8 || (k >= 17 && k < 22) || k == 31 || k == 32 || (k >= 36 && k < 42) || k == 48 || k == 49 || k == 50 || k == 58 ||
                         k == 59 || k == 60 || k == 61 || k == 67;
      EXPECT_EQ(t.neutral(v, 0) < 0, right) << "iBUG " << k << " -> vertex " << v;
    }
  }

  // The mean of the 21 ground-truth faces, each aligned to the first by a similarity.
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(faces)) {
    if (e.path().extension() == ".pts") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 21u);
  std::vector<Eigen::MatrixX2d> shapes;
  for (const auto& f : files) {
    auto p = schema::read_pts(f);
    ASSERT_TRUE(p) << p.error().message();
    ASSERT_EQ(p->rows(), 68) << f;
    shapes.push_back(*p);
  }
  Eigen::MatrixX2d mean = Eigen::MatrixX2d::Zero(68, 2);
  for (const auto& s : shapes) {
    auto a = numerics::fit_similarity_2d(s, shapes[0]);
    ASSERT_TRUE(a) << a.error().message();
    mean += a->apply(s);
  }
  mean /= double(shapes.size());

  const Eigen::MatrixX2d projected = frontal_ibug(t);
  auto a = numerics::fit_similarity_2d(projected, mean);
  ASSERT_TRUE(a) << a.error().message();
  const double iod = (mean.row(36) - mean.row(45)).norm();
  const double rms_percent = 100 * numerics::rms_distance(a->apply(projected), mean) / iod;
  std::cout << "ibug68 vs the mean of " << shapes.size() << " faces68 faces: RMS " << rms_percent << "% of the inter-ocular distance\n";
  RecordProperty("ibug68_rms_percent_iod", std::to_string(rms_percent));
  // Bound: 4.4% is measured. One face template against a mean of 21 real faces (mixed poses and
  // expressions) cannot reach 0; the widely copied MediaPipe-to-68 list scores 6.4% here, and a
  // map with one eye's corners swapped 6.7%. 5% keeps this map and refuses such mistakes.
  EXPECT_LT(rms_percent, 5.0);
  // No single point far off: each within 12% of the inter-ocular distance.
  const Eigen::MatrixX2d aligned = a->apply(projected);
  for (int k = 0; k < 68; ++k) EXPECT_LT((aligned.row(k) - mean.row(k)).norm() / iod, 0.12) << "iBUG " << k;
}

}  // namespace
}  // namespace avateer::face
