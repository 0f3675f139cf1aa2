// compute_symmetry on hand-made meshes, and the k-d tree under it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "avateer/blendshapes/symmetry.h"
#include "symmetry_kdtree.h"
#include "symmetry_test_meshes.h"

namespace avateer::face {
namespace {

using testmesh::Grid;
using testmesh::symmetric_grid;

void expect_involution(const SymmetryResult& s) {
  for (std::size_t i = 0; i < s.map.size(); ++i) {
    if (!s.map[i]) continue;
    ASSERT_GE(*s.map[i], 0);
    ASSERT_LT(static_cast<std::size_t>(*s.map[i]), s.map.size());
    EXPECT_EQ(s.map[static_cast<std::size_t>(*s.map[i])], static_cast<int>(i)) << i;
  }
  std::vector<int> unmatched;
  for (std::size_t i = 0; i < s.map.size(); ++i) {
    if (!s.map[i]) unmatched.push_back(static_cast<int>(i));
  }
  EXPECT_EQ(s.unmatched, unmatched);
  EXPECT_DOUBLE_EQ(s.paired_ratio, 1.0 - static_cast<double>(unmatched.size()) / static_cast<double>(s.map.size()));
}

// residual recomputed from its definition, with the returned plane and map.
double residual_of(const Eigen::MatrixX3d& v, const SymmetryResult& s) {
  const Eigen::Vector3d n = s.plane_normal;
  const Eigen::VectorXd along = v * n;
  const double width = along.maxCoeff() - along.minCoeff();
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i < s.map.size(); ++i) {
    if (!s.map[i]) continue;
    const Eigen::Vector3d p = v.row(static_cast<Eigen::Index>(i)).transpose();
    const Eigen::Vector3d r = p - 2 * (n.dot(p) - s.plane_offset) * n;
    sum += (r - v.row(*s.map[i]).transpose()).squaredNorm();
    ++count;
  }
  return count ? std::sqrt(sum / count) / width : 0;
}

TEST(SymmetryPointTree, MatchesBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixX3d pts(500, 3);
  for (int i = 0; i < pts.rows(); ++i) pts.row(i) << u(rng), u(rng), 0.1 * u(rng);
  for (int i = 400; i < 500; ++i) pts.row(i) = pts.row(i - 400);  // exact duplicates: ties
  pts.row(450) = pts.row(451);
  const detail::SymmetryPointTree tree(pts);
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d x = q < 100 ? Eigen::Vector3d(pts.row(q).transpose()) : Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng));
    int best = -1;
    double best_d2 = std::numeric_limits<double>::infinity();
    std::vector<detail::PointHit> all;
    const double r = 0.15;
    for (int i = 0; i < pts.rows(); ++i) {
      const double d2 = (pts.row(i).transpose() - x).squaredNorm();
      if (d2 < best_d2) {
        best = i;
        best_d2 = d2;
      }
      if (d2 <= r * r) all.push_back({i, d2});
    }
    const detail::PointHit h = tree.nearest(x);
    EXPECT_EQ(h.index, best) << q;  // strict < above keeps the smallest index among ties
    EXPECT_EQ(h.squared_distance, best_d2);
    std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.squared_distance < b.squared_distance; });
    const std::vector<detail::PointHit> got = tree.within(x, r);
    ASSERT_EQ(got.size(), all.size()) << q;
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].index, all[k].index);
      EXPECT_EQ(got[k].squared_distance, all[k].squared_distance);
    }
  }
  const detail::SymmetryPointTree same(Eigen::MatrixX3d::Ones(40, 3));  // every point coincides
  EXPECT_EQ(same.nearest(Eigen::Vector3d::Zero()).index, 0);
  EXPECT_EQ(same.within(Eigen::Vector3d::Ones(), 0).size(), 40u);
}

TEST(Symmetry, CanonicalGridIsExact) {
  for (const bool mirrored : {true, false}) {
    const Grid g = symmetric_grid(8, 10, mirrored, 0);
    const Result<SymmetryResult> s = compute_symmetry(g.mesh.vertices, g.mesh.triangles);
    ASSERT_TRUE(s) << s.error().message();
    EXPECT_NEAR((s->plane_normal - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12) << "mirrored triangulation " << mirrored;
    EXPECT_NEAR(s->plane_offset, 0, 1e-12);
    EXPECT_EQ(s->map, g.truth) << "mirrored triangulation " << mirrored;
    EXPECT_TRUE(s->unmatched.empty());
    EXPECT_EQ(s->paired_ratio, 1.0);
    EXPECT_LT(s->residual, 1e-12);
    expect_involution(*s);
  }
}

// Any rigid placement, any vertex order: the plane is Q x = Q (1,0,0) through the translation, and
// the map is the grid's own.
TEST(Symmetry, FindsThePlaneOfAMovedMesh) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int trial = 0; trial < 8; ++trial) {
    const Grid g = symmetric_grid(7, 9, trial % 2 == 0, 100 + trial);
    const Eigen::Matrix3d q = testmesh::random_rotation(rng);
    const Eigen::Vector3d t(u(rng), u(rng), u(rng));
    const double scale = trial == 3 ? 250.0 : 1.0;  // units do not matter
    const Eigen::MatrixX3d moved = ((g.mesh.vertices * scale) * q.transpose()).rowwise() + t.transpose();
    const Result<SymmetryResult> s = compute_symmetry(moved, g.mesh.triangles);
    ASSERT_TRUE(s) << s.error().message();
    Eigen::Vector3d truth = q.col(0);
    int axis = 0;
    truth.cwiseAbs().maxCoeff(&axis);
    if (truth(axis) < 0) truth = -truth;  // the documented sign: largest component positive
    EXPECT_LT((s->plane_normal - truth).norm(), 1e-6) << "trial " << trial;
    EXPECT_NEAR(s->plane_offset, truth.dot(t), 1e-6 * scale) << "trial " << trial;
    EXPECT_EQ(s->map, g.truth) << "trial " << trial;
    EXPECT_EQ(s->paired_ratio, 1.0);
    EXPECT_LT(s->residual, 1e-9);
    EXPECT_NEAR(s->residual, residual_of(moved, *s), 1e-15);
    expect_involution(*s);
  }
}

// When two principal variances are equal their axes are arbitrary (PCA gives no usable guess); the
// plane is still found (from the +X guess, a principal axis or the directions sampled in their
// plane: this test does not tell which).
TEST(Symmetry, EqualPrincipalVariancesStillFindThePlane) {
  Grid g = symmetric_grid(8, 10, true, 31);
  Eigen::MatrixX3d& v = g.mesh.vertices;
  const Eigen::RowVector3d mean = v.colwise().mean();
  const Eigen::MatrixX3d c = v.rowwise() - mean;
  const double var_x = c.col(0).squaredNorm(), var_y = c.col(1).squaredNorm();
  v.col(1) = mean(1) + c.col(1).array() * std::sqrt(var_x / var_y);  // now var_y == var_x
  const Eigen::Matrix3d spin = Eigen::AngleAxisd(0.65, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::MatrixX3d turned = v * spin.transpose();
  const SymmetryResult s = compute_symmetry(turned, g.mesh.triangles).value();
  EXPECT_LT((s.plane_normal - spin.col(0)).norm(), 1e-6);
  EXPECT_EQ(s.map, g.truth);
}

// A bump raised on one side only: its vertices and their would-be mirrors have no partner; the
// rest pairs exactly and the plane is unmoved.
TEST(Symmetry, AsymmetricPartIsUnmatched) {
  const int k_half = 8, r_max = 10;
  for (const bool topology : {true, false}) {
    Grid g = symmetric_grid(k_half, r_max, true, 7);
    std::set<int> bump, mirror;
    for (int r = 3; r <= 5; ++r) {
      for (int k = 12; k <= 14; ++k) {
        g.mesh.vertices(g.at(k, r), 2) += 0.3;  // 15% of the width 2: far outside the 1% tolerance
        bump.insert(g.at(k, r));
        mirror.insert(g.at(2 * k_half - k, r));
      }
    }
    SymmetryOptions options;
    options.check_topology = topology;
    const SymmetryResult s = compute_symmetry(g.mesh.vertices, g.mesh.triangles, options).value();
    EXPECT_LT((s.plane_normal - Eigen::Vector3d::UnitX()).norm(), 1e-9);
    for (int v : bump) EXPECT_FALSE(s.map[static_cast<std::size_t>(v)]) << "bump vertex " << v;
    for (int v : mirror) EXPECT_FALSE(s.map[static_cast<std::size_t>(v)]) << "mirror of a bump vertex " << v;
    // Every vertex two or more grid steps from both patches keeps its true partner.
    int far = 0;
    for (int r = 0; r <= r_max; ++r) {
      for (int k = 0; k <= 2 * k_half; ++k) {
        const int kk = std::min(k, 2 * k_half - k);  // the patches are at columns 12..14 and 2..4
        const bool near_patch = r >= 1 && r <= 7 && kk >= 0 && kk <= 6;
        if (near_patch) continue;
        ++far;
        EXPECT_EQ(s.map[static_cast<std::size_t>(g.at(k, r))], g.truth[static_cast<std::size_t>(g.at(k, r))]) << k << "," << r;
      }
    }
    EXPECT_EQ(far, 17 * 11 - 7 * 14);  // all but rows 1..7 of columns 0..6 and 10..16
    EXPECT_LE(s.paired_ratio, 1.0 - 18.0 / g.mesh.vertices.rows());
    EXPECT_LT(s.residual, 1e-12);
    expect_involution(s);
  }
}

// Coincident mirror candidates: the grid is cut along row r = 5 into two sheets, the seam's vertices
// duplicated (as at a UV seam). Reflecting a seam vertex lands exactly on two vertices, one in
// each sheet; only the one-rings tell which is the mirror.
TEST(Symmetry, TopologySeparatesCoincidentCandidates) {
  const int k_half = 6, r_max = 10, seam = 5, cols = 2 * k_half + 1;
  Grid g = symmetric_grid(k_half, r_max, true, 0);
  const int n0 = static_cast<int>(g.mesh.vertices.rows());
  Eigen::MatrixX3d v(n0 + cols, 3);
  v.topRows(n0) = g.mesh.vertices;
  for (int k = 0; k < cols; ++k) v.row(n0 + k) = g.mesh.vertices.row(g.at(k, seam));  // the upper sheet's copies
  auto upper_copy = [&](int k) { return n0 + k; };
  Eigen::MatrixX3i f = g.mesh.triangles;
  for (Eigen::Index t = 0; t < f.rows(); ++t) {
    // A triangle of the upper sheet has a corner above the seam; it uses the copies.
    bool upper = false;
    for (int c = 0; c < 3; ++c) upper = upper || v(f(t, c), 1) > v(g.at(0, seam), 1);
    if (!upper) continue;
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < cols; ++k) {
        if (f(t, c) == g.at(k, seam)) f(t, c) = upper_copy(k);
      }
    }
  }
  std::vector<std::optional<int>> truth = g.truth;
  truth.resize(static_cast<std::size_t>(n0 + cols));
  for (int k = 0; k < cols; ++k) truth[static_cast<std::size_t>(upper_copy(k))] = upper_copy(cols - 1 - k);

  const SymmetryResult s = compute_symmetry(v, f).value();
  EXPECT_EQ(s.map, truth);
  EXPECT_EQ(s.paired_ratio, 1.0);
  expect_involution(s);

  // Without the one-rings, the two copies of a seam position have the same reflection, choose the
  // same candidate, and at most one of them can be chosen back: the seam cannot pair correctly.
  SymmetryOptions distance_only;
  distance_only.check_topology = false;
  const SymmetryResult d = compute_symmetry(v, f, distance_only).value();
  int correct = 0;
  for (int k = 0; k < cols; ++k) {
    correct += d.map[static_cast<std::size_t>(g.at(k, seam))] == truth[static_cast<std::size_t>(g.at(k, seam))];
    correct += d.map[static_cast<std::size_t>(upper_copy(k))] == truth[static_cast<std::size_t>(upper_copy(k))];
  }
  EXPECT_LE(correct, cols);
  expect_involution(d);
}

// The tolerance is a fraction of the width: a partner moved by 0.5% of it still pairs (at 1%), one
// moved by 2% does not.
TEST(Symmetry, ToleranceIsAFractionOfTheWidth) {
  for (const double shift : {0.005, 0.02}) {
    Grid g = symmetric_grid(8, 10, true, 0);
    const int a = g.at(11, 6), b = g.at(5, 6);  // mirror partners
    g.mesh.vertices(a, 1) += shift * 2.0;       // the width (extent in x) is 2
    const SymmetryResult s = compute_symmetry(g.mesh.vertices, g.mesh.triangles).value();
    if (shift < 0.01) {
      EXPECT_EQ(s.map[static_cast<std::size_t>(a)], b);
      EXPECT_EQ(s.map, g.truth);
      // Only the moved pair is off: residual = sqrt(2 d^2 / N) / width, up to the refit's tilt.
      const double expected = std::sqrt(2 * (shift * 2.0) * (shift * 2.0) / g.mesh.vertices.rows()) / 2.0;
      EXPECT_NEAR(s.residual, expected, 0.02 * expected);
    } else {
      EXPECT_FALSE(s.map[static_cast<std::size_t>(a)]);
      EXPECT_FALSE(s.map[static_cast<std::size_t>(b)]);
    }
    EXPECT_NEAR(s.residual, residual_of(g.mesh.vertices, s), 1e-15);
    expect_involution(s);
  }
}

// A sheet symmetric about both x = 0 and y = 0 (z = x^2 + 2 y^2 over a 2 x 1.2 rectangle): both
// planes pair everything exactly, and the documented tie-break takes the normal nearer +X.
TEST(Symmetry, TwoExactPlanesPreferX) {
  const int cols = 17, rows = 13;
  Eigen::MatrixX3d v(cols * rows, 3);
  for (int r = 0; r < rows; ++r) {
    for (int k = 0; k < cols; ++k) {
      const double x = (k - 8) / 8.0, y = 0.6 * (r - 6) / 6.0;
      v.row(r * cols + k) << x, y, x * x + 2 * y * y;
    }
  }
  std::vector<Eigen::Vector3i> t;
  for (int r = 0; r + 1 < rows; ++r) {
    for (int k = 0; k + 1 < cols; ++k) {
      const int a = r * cols + k, b = a + 1, c = a + cols + 1, d = a + cols;
      t.emplace_back(a, b, c);
      t.emplace_back(a, c, d);
    }
  }
  Eigen::MatrixX3i f(static_cast<Eigen::Index>(t.size()), 3);
  for (std::size_t k = 0; k < t.size(); ++k) f.row(static_cast<Eigen::Index>(k)) = t[k].transpose();
  const SymmetryResult s = compute_symmetry(v, f).value();
  EXPECT_LT((s.plane_normal - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  for (int r = 0; r < rows; ++r) {
    for (int k = 0; k < cols; ++k) EXPECT_EQ(s.map[static_cast<std::size_t>(r * cols + k)], r * cols + (cols - 1 - k));
  }
}

TEST(Symmetry, PointCloudWithoutTrianglesPairsByDistance) {
  const Grid g = symmetric_grid(5, 6, true, 3);
  const SymmetryResult s = compute_symmetry(g.mesh.vertices, Eigen::MatrixX3i(0, 3)).value();
  EXPECT_EQ(s.map, g.truth);
}

TEST(Symmetry, RefusesBadInput) {
  Eigen::MatrixX3d one(1, 3);
  one << 0, 0, 0;
  Result<SymmetryResult> s = compute_symmetry(one, Eigen::MatrixX3i(0, 3));
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "vertices");
  EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);

  Grid g = symmetric_grid(3, 3, true, 0);
  Eigen::MatrixX3d nan = g.mesh.vertices;
  nan(4, 2) = std::numeric_limits<double>::infinity();
  s = compute_symmetry(nan, g.mesh.triangles);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "vertices[4]");

  Eigen::MatrixX3i bad = g.mesh.triangles;
  bad(2, 1) = static_cast<int>(g.mesh.vertices.rows());
  s = compute_symmetry(g.mesh.vertices, bad);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "triangles[2]");

  for (const double tol : {0.0, -0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    SymmetryOptions o;
    o.match_tolerance = tol;
    s = compute_symmetry(g.mesh.vertices, g.mesh.triangles, o);
    ASSERT_FALSE(s) << tol;
    EXPECT_EQ(s.error().field(), "options.match_tolerance");
  }

  s = compute_symmetry(Eigen::MatrixX3d::Ones(5, 3), Eigen::MatrixX3i(0, 3));
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().what().find("coincide"), std::string::npos) << s.error().message();
}

}  // namespace
}  // namespace avateer::face
