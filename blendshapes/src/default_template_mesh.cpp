// The default template's surface: a grid on a deformed cylinder around the head, cut along the eye
// and mouth rows, sculpted with smooth analytic bumps and dents (default_template.h).
//
// Construction of a vertex at grid node (row i, column j >= 0):
// 1. height: the row's midline height row_y[i], lifted toward the ear where the jaw line rises
//    (the bottom row follows the jaw from the chin up to the ear lobe), then the eye opening (the
//    lid rows above the cut move up, those below move down, as an almond) and the lip gap;
// 2. around the head: angle a = col_angle[j]; x = A(y) sin a and
//    z = B(y) cos a (1 + k(y) sin^2 a), a cross-section flatter in front than an ellipse;
// 3. features: z += the sum of smooth bumps and dents in (|x|, y) (brow ridge, eye sockets and
//    the eyeball under the lids, nose bridge, tip, wings and nostrils, lips, chin, cheekbones).
// Columns j < 0 are the exact mirror (x negated) of columns -j.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <utility>

#include "avateer/data_schema/check.h"
#include "default_template_internal.h"

namespace avateer::face::default_face {
namespace {

constexpr double kPi = 3.14159265358979323846;

// --- Landmark levels (metres; see default_template.h for the proportions) ---
constexpr double kChinY = -0.115;         // menton, the bottom of the chin
constexpr double kLabiomentalY = -0.088;  // the fold under the lower lip
constexpr double kMouthY = -0.068;        // stomion, where the lips meet
constexpr double kNoseBaseY = -0.046;     // subnasale
constexpr double kNoseTipY = -0.034;      // pronasale
constexpr double kEyeY = 0.0;             // the eye corners (the origin's height)
constexpr double kBrowY = 0.022;          // the brows
constexpr double kBrowTopY = 0.035;       // the top of the brows
constexpr double kTopY = 0.075;           // the top of the forehead (hairline)
constexpr double kEyeInnerX = 0.016;      // inner eye corner (intercanthal width 0.032)
constexpr double kEyeOuterX = 0.046;      // outer eye corner (eye fissure 0.030 long)
constexpr double kMouthInnerX = 0.021;    // where the lips stop touching (inner lip corner)
constexpr double kMouthOuterX = 0.025;    // outer lip corner (mouth 0.050 wide)

// --- The eye opening: how far the lid margins stand from the eye row, and how far the rows
// around follow them (each radius > 2 x its opening so the rows never cross) ---
constexpr double kUpperLidOpening = 0.0068;  // palpebral fissure height 0.0104 with the lower lid
constexpr double kLowerLidOpening = 0.0036;
constexpr double kUpperLidReach = 0.016;
constexpr double kLowerLidReach = 0.010;
constexpr double kUpperLidPeak = 0.45;  // the upper lid is highest a little toward the nose
constexpr double kLowerLidPeak = 0.58;  // the lower lid lowest a little toward the ear
constexpr double kLipGap = 0.0004;      // lips at rest: touching, kept apart by 0.4 mm

// Grid cells between consecutive landmark levels at density 1 (about 4-5 mm around the features,
// 9 mm on the forehead and toward the ears).
constexpr int kRowCells[] = {5, 5, 6, 3, 7, 5, 3, 4};  // chin-fold-mouth-nose base-tip-eyes-brows-brow top-top
constexpr int kColCells[] = {3, 2, 1, 4, 7};           // midline-eye inner-mouth inner-outer-eye outer-ear

// A monotone cubic (Fritsch-Carlson) through (x, y) knots with increasing x, clamped outside.
class Profile {
 public:
  Profile(std::initializer_list<std::pair<double, double>> knots) : k_(knots) {
    const std::size_t n = k_.size();
    std::vector<double> d(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) d[i] = (k_[i + 1].second - k_[i].second) / (k_[i + 1].first - k_[i].first);
    m_.assign(n, 0.0);
    m_[0] = d[0];
    m_[n - 1] = d[n - 2];
    for (std::size_t i = 1; i + 1 < n; ++i) m_[i] = d[i - 1] * d[i] <= 0 ? 0.0 : (d[i - 1] + d[i]) / 2;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      if (d[i] == 0) {
        m_[i] = m_[i + 1] = 0;
        continue;
      }
      const double a = m_[i] / d[i], b = m_[i + 1] / d[i], s = a * a + b * b;
      if (s > 9) {
        const double t = 3 / std::sqrt(s);
        m_[i] = t * a * d[i];
        m_[i + 1] = t * b * d[i];
      }
    }
  }
  double operator()(double x) const {
    if (x <= k_.front().first) return k_.front().second;
    if (x >= k_.back().first) return k_.back().second;
    std::size_t i = 0;
    while (x > k_[i + 1].first) ++i;
    const double h = k_[i + 1].first - k_[i].first, t = (x - k_[i].first) / h;
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * k_[i].second + (t3 - 2 * t2 + t) * h * m_[i] + (-2 * t3 + 3 * t2) * k_[i + 1].second + (t3 - t2) * h * m_[i + 1];
  }

 private:
  std::vector<std::pair<double, double>> k_;
  std::vector<double> m_;
};

double gauss(double dx, double rx, double dy, double ry) { return std::exp(-(dx / rx) * (dx / rx) - (dy / ry) * (dy / ry)); }
double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// The head's shape: half-width to the ears A(y), depth in front of the ears B(y), front flattening
// k(y), and the jaw line (the bottom boundary's height by angle fraction u = angle / (pi/2)).
struct Head {
  Profile width{{-0.115, 0.052}, {-0.085, 0.057}, {-0.06, 0.064}, {-0.035, 0.071}, {-0.01, 0.073}, {0.02, 0.068}, {0.045, 0.064}, {0.075, 0.058}};
  Profile depth{{-0.115, 0.089}, {-0.105, 0.097}, {-0.095, 0.098}, {-0.08, 0.099}, {-0.065, 0.101}, {-0.05, 0.099},
                {-0.03, 0.096},  {0.0, 0.094},    {0.025, 0.096},  {0.05, 0.094},  {0.075, 0.086}};
  Profile flat{{-0.09, 0.10}, {-0.06, 0.14}, {-0.02, 0.34}, {0.075, 0.36}};
  Profile jaw{{0.0, -0.115}, {0.2, -0.112}, {0.4, -0.102}, {0.6, -0.087}, {0.72, -0.072}, {0.85, -0.045}, {1.0, -0.015}};
  // The nose ridge: height above the cheeks and half-width along the midline.
  Profile ridge{{-0.050, 0.0},   {-0.046, 0.002},  {-0.041, 0.012}, {-0.036, 0.0215}, {-0.031, 0.022},
                {-0.02, 0.0165}, {-0.005, 0.0095}, {0.006, 0.0035}, {0.014, 0.0}};
  Profile ridge_width{{-0.045, 0.0135}, {-0.033, 0.0115}, {-0.02, 0.0095}, {0.01, 0.0075}};
};

// The sculpted relief, added to z, at (ax = |x|, y).
double relief(const Head& head, double ax, double y) {
  double f = 0;
  // Brow ridge: a soft ridge along an arched line above each eye, fading toward the temples.
  const double brow_line = 0.017 + 0.006 * gauss(ax - 0.032, 0.02, 0, 1);
  f += 0.0045 * gauss(0, 1, y - brow_line, 0.009) * (1 - smoothstep(0.05, 0.068, ax));
  f += 0.0025 * gauss(ax, 0.012, y - 0.016, 0.008);  // glabella, above the nasion
  // Eye socket, and the eyeball under the lids (a smooth cap).
  f -= 0.0105 * gauss(ax - 0.031, 0.019, y + 0.001, 0.014);
  const double r2 = (ax - 0.031) * (ax - 0.031) / (0.017 * 0.017) + (y - 0.0015) * (y - 0.0015) / (0.0125 * 0.0125);
  if (r2 < 1) f += 0.0068 * (1 - r2) * (1 - r2);
  // Nose: ridge from the nasion to the tip and under it to the base, with a rounder tip.
  const double w = head.ridge_width(y);
  f += head.ridge(y) * std::exp(-std::pow(ax / w, 2.4));
  f += 0.003 * gauss(ax, 0.0075, y + 0.032, 0.0065);
  // Nose wings (alae) with the crease around them, nostrils under them.
  f += 0.009 * gauss(ax - 0.0142, 0.0062, y + 0.0395, 0.0062);
  f -= 0.0018 * gauss(ax - 0.0212, 0.0024, y + 0.040, 0.007);
  f -= 0.0035 * gauss(ax - 0.0065, 0.0035, y + 0.0435, 0.0025);
  // Mouth: the dental arch carries the lips forward; upper and lower lip; lips rolled in where
  // they meet; corners set back; the fold under the lower lip.
  f += 0.0055 * gauss(ax, 0.028, 0, 1) * smoothstep(-0.105, -0.08, y) * (1 - smoothstep(-0.05, -0.03, y));
  f += 0.0038 * std::exp(-std::pow(ax / 0.019, 4)) * gauss(0, 1, y + 0.0628, 0.0042);
  f += 0.0046 * std::exp(-std::pow(ax / 0.018, 4)) * gauss(0, 1, y + 0.0745, 0.0052);
  f -= 0.0022 * gauss(0, 1, y - kMouthY, 0.0018) * std::exp(-std::pow(ax / 0.021, 4));
  f -= 0.0018 * gauss(ax - 0.024, 0.004, y - kMouthY, 0.004);
  f -= 0.0028 * gauss(ax, 0.02, y + 0.087, 0.004);
  // Philtrum: a shallow groove from the nose base to the upper lip.
  f -= 0.0007 * gauss(ax, 0.0028, y + 0.054, 0.006);
  // Chin, cheekbones.
  f += 0.0065 * gauss(ax, 0.017, y + 0.101, 0.009);
  f += 0.0045 * gauss(ax - 0.048, 0.016, y + 0.018, 0.013);
  return f;
}

// Opening of the lids at fraction t in (0, 1) from the inner to the outer corner.
double lid_opening(double t, double height, double peak) {
  const double g = std::log(0.5) / std::log(peak);  // t^g = 0.5 at the peak
  return height * std::pow(std::sin(kPi * std::pow(t, g)), 0.75);
}

std::vector<double> subdivide(const std::vector<double>& levels, const int* cells, double density) {
  std::vector<double> out;
  for (std::size_t s = 0; s + 1 < levels.size(); ++s) {
    const int n = std::max(1, static_cast<int>(std::lround(cells[s] * density)));
    for (int k = 0; k < n; ++k) out.push_back(levels[s] + (levels[s + 1] - levels[s]) * k / n);
  }
  out.push_back(levels.back());
  return out;
}

int index_of(const std::vector<double>& v, double x) {
  return static_cast<int>(std::min_element(v.begin(), v.end(), [x](double a, double b) { return std::abs(a - x) < std::abs(b - x); }) - v.begin());
}

}  // namespace

bool inside_cut(const Layout& l, int row, int col) {
  const int c = std::abs(col);
  if (row == l.eye_row) return c > l.eye_inner_col && c < l.eye_outer_col;
  if (row == l.mouth_row) return c < l.mouth_inner_col;
  return false;
}

int Mesh::vertex(int row, int col, Copy copy) const {
  if (row < 0 || row >= layout.rows() || col < -layout.half || col > layout.half) return -1;
  return index[(static_cast<std::size_t>(row) * layout.cols() + (col + layout.half)) * 2 + (copy == Copy::kMain ? 0 : 1)];
}

Mesh build_mesh(double density) {
  AVATEER_CHECK(density >= 0.5 && density <= 3.0) << "avateer::face::generate_default_template: density must be in [0.5, 3], found " << density;
  const Head head;
  Mesh mesh;
  Layout& l = mesh.layout;
  l.row_y = subdivide({kChinY, kLabiomentalY, kMouthY, kNoseBaseY, kNoseTipY, kEyeY, kBrowY, kBrowTopY, kTopY}, kRowCells, density);
  l.eye_row = index_of(l.row_y, kEyeY);
  l.mouth_row = index_of(l.row_y, kMouthY);
  const double a_eye = head.width(kEyeY), a_mouth = head.width(kMouthY);
  const std::vector<double> col_levels = {
      0.0,    std::asin(kEyeInnerX / a_eye), std::asin(kMouthInnerX / a_mouth), std::asin(kMouthOuterX / a_mouth), std::asin(kEyeOuterX / a_eye),
      kPi / 2};
  l.col_angle = subdivide(col_levels, kColCells, density);
  l.half = static_cast<int>(l.col_angle.size()) - 1;
  l.eye_inner_col = index_of(l.col_angle, col_levels[1]);
  l.mouth_inner_col = index_of(l.col_angle, col_levels[2]);
  l.mouth_outer_col = index_of(l.col_angle, col_levels[3]);
  l.eye_outer_col = index_of(l.col_angle, col_levels[4]);

  // Vertex order: main vertices row by row from the chin up, each row from -X to +X; then the
  // below-cut copies in the same order.
  const int rows = l.rows(), cols = l.cols();
  mesh.index.assign(static_cast<std::size_t>(rows) * cols * 2, -1);
  for (int copy = 0; copy < 2; ++copy) {
    for (int i = 0; i < rows; ++i) {
      for (int j = -l.half; j <= l.half; ++j) {
        if (copy == 1 && !inside_cut(l, i, j)) continue;
        mesh.index[(static_cast<std::size_t>(i) * cols + (j + l.half)) * 2 + copy] = static_cast<int>(mesh.grid.size());
        mesh.grid.push_back({i, j, copy == 0 ? Copy::kMain : Copy::kBelowCut});
      }
    }
  }
  const int n = static_cast<int>(mesh.grid.size());
  mesh.positions.resize(n, 3);
  mesh.mirror.resize(n);
  const double a_in = l.col_angle[l.eye_inner_col], a_out = l.col_angle[l.eye_outer_col];
  for (int v = 0; v < n; ++v) {
    const GridVertex g = mesh.grid[v];
    mesh.mirror[v] = mesh.vertex(g.row, -g.col, g.copy);
    if (g.col < 0) continue;  // mirrored below
    const double angle = l.col_angle[g.col];
    const double ideal = l.row_y[g.row];
    // 1. Height: rows lifted toward the ear above the rising jaw line (exactly 0 on the midline).
    const double h = ideal - kChinY, span = kTopY - kChinY;
    const double rise = head.jaw(angle / (kPi / 2)) - kChinY;
    const double reach = std::max(0.025, 2 * rise);
    const double row_y = ideal + rise * (std::exp(-h / reach) - std::exp(-span / reach) * h / span);
    double y = row_y;
    const bool below_cut = g.copy == Copy::kBelowCut;
    if (g.col > l.eye_inner_col && g.col < l.eye_outer_col) {
      const double t = (angle - a_in) / (a_out - a_in), d = ideal - kEyeY;
      if (d > 0 || (d == 0 && !below_cut)) {
        const double f = std::max(0.0, 1 - d / kUpperLidReach);
        y += lid_opening(t, kUpperLidOpening, kUpperLidPeak) * f * f;
      } else {
        const double f = std::max(0.0, 1 + d / kLowerLidReach);
        y -= lid_opening(1 - t, kLowerLidOpening, 1 - kLowerLidPeak) * f * f;
      }
    }
    if (g.row == l.mouth_row && g.col < l.mouth_inner_col) y += below_cut ? -kLipGap / 2 : kLipGap / 2;
    // 2-3. Around the head (x from the row's height before the openings, so that the two margins
    // of a cut share their x), then the relief.
    const double s = std::sin(angle), x = head.width(row_y) * s;
    const double z = head.depth(y) * std::cos(angle) * (1 + head.flat(y) * s * s) + relief(head, x, y);
    mesh.positions.row(v) << x, y, z;
  }
  for (int v = 0; v < n; ++v) {
    if (mesh.grid[v].col < 0)
      mesh.positions.row(v) << -mesh.positions(mesh.mirror[v], 0), mesh.positions(mesh.mirror[v], 1), mesh.positions(mesh.mirror[v], 2);
  }

  // Triangles: each quad of the +X half split along its shorter diagonal, then mirrored (order
  // reversed to stay counter-clockwise). A quad above a cut uses the main (upper margin) vertex,
  // a quad below it the below-cut copy.
  std::vector<Eigen::Vector3i> tris;
  auto corner = [&](int row, int col, bool quad_above) {
    return mesh.vertex(row, col, inside_cut(l, row, col) && !quad_above ? Copy::kBelowCut : Copy::kMain);
  };
  for (int i = 0; i + 1 < rows; ++i) {
    std::vector<Eigen::Vector3i> band;
    for (int j = 0; j < l.half; ++j) {
      const int a = corner(i, j, true), b = corner(i, j + 1, true);
      const int c = corner(i + 1, j + 1, false), d = corner(i + 1, j, false);
      const double ac = (mesh.positions.row(a) - mesh.positions.row(c)).squaredNorm();
      const double bd = (mesh.positions.row(b) - mesh.positions.row(d)).squaredNorm();
      if (ac <= bd) {
        band.emplace_back(a, b, c);
        band.emplace_back(a, c, d);
      } else {
        band.emplace_back(a, b, d);
        band.emplace_back(b, c, d);
      }
    }
    for (auto it = band.rbegin(); it != band.rend(); ++it) {
      tris.emplace_back(mesh.mirror[(*it)(0)], mesh.mirror[(*it)(2)], mesh.mirror[(*it)(1)]);
    }
    tris.insert(tris.end(), band.begin(), band.end());
  }
  mesh.triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f) mesh.triangles.row(static_cast<Eigen::Index>(f)) = tris[f].transpose();
  return mesh;
}

}  // namespace avateer::face::default_face
