// The default template's manifest: semantic groups, symmetry map, the 68-point correspondence and
// the chin anchor, all read off the construction grid (default_template_mesh.cpp).
//
// Groups are defined on the face's left half (x > 0) and mirrored through the construction's
// symmetry map, so that left_* and right_* are exact mirror images; the groups across the midline
// are predicates of |x| and therefore symmetric too. iBUG points on the face's left (+X) and on
// the midline are picked; those on its right are their mirrors.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/semantic_groups.h"
#include "default_template_internal.h"

namespace avateer::face::default_face {
namespace {

// Group bounds (metres), read with the proportions in default_template.h.
constexpr double kForeheadBottomY = 0.031;    // above the brows
constexpr double kGlabellaHalfWidth = 0.011;  // the forehead reaches down between the brows...
constexpr double kGlabellaBottomY = 0.009;    // ...to just above the nasion
constexpr double kLipHalfWidth = 0.028;       // lips and their skin, a little past the corners
constexpr double kUpperLipTopY = -0.046;      // the nose base
constexpr double kLowerLipBottomY = -0.090;   // the fold under the lower lip
constexpr double kChinTopY = -0.089;
constexpr double kChinHalfWidth = 0.033;
constexpr double kJawLineSlope = 0.9;       // the jaw's upper edge rises from the mouth corner toward the ear lobe
constexpr double kUpperLidHeight = 0.0105;  // grid rows of the upper lid fold above the eye row
constexpr double kLowerLidHeight = 0.0075;

// iBUG points on the face's left half and their mirrors on the right (0-based 300-W order).
constexpr std::array<std::pair<int, int>, 29> kIbugPairs = {{
    {16, 0},  {15, 1},  {14, 2},  {13, 3},  {12, 4},  {11, 5},  {10, 6}, {9, 7},  // jaw
    {26, 17}, {25, 18}, {24, 19}, {23, 20}, {22, 21},                             // brows
    {35, 31}, {34, 32},                                                           // nostril base
    {45, 36}, {44, 37}, {43, 38}, {42, 39}, {47, 40}, {46, 41},                   // eyes
    {54, 48}, {53, 49}, {52, 50}, {55, 59}, {56, 58},                             // outer lip
    {64, 60}, {63, 61}, {65, 67},                                                 // inner lip
}};

struct Picker {
  const Mesh& mesh;
  // The vertex among those passing `keep` nearest to (x, y) in the frontal projection.
  int nearest(double x, double y, const std::function<bool(int)>& keep) const {
    int best = -1;
    double best_d = 0;
    for (int v = 0; v < static_cast<int>(mesh.grid.size()); ++v) {
      if (!keep(v)) continue;
      const double d = std::hypot(mesh.positions(v, 0) - x, mesh.positions(v, 1) - y);
      if (best < 0 || d < best_d) {
        best = v;
        best_d = d;
      }
    }
    return best;
  }
};

}  // namespace

schema::TemplateManifest build_manifest(const Mesh& mesh) {
  const Layout& l = mesh.layout;
  const int n = static_cast<int>(mesh.grid.size());
  schema::TemplateManifest m;
  m.id = std::string(kDefaultTemplateId);
  m.mesh_file = std::string(kDefaultTemplateMeshFile);
  m.vertex_count = n;
  m.units = "m";
  m.symmetry.resize(n);
  for (int v = 0; v < n; ++v) m.symmetry[v] = mesh.mirror[v];

  auto x = [&](int v) { return mesh.positions(v, 0); };
  auto ax = [&](int v) { return std::abs(mesh.positions(v, 0)); };
  auto y = [&](int v) { return mesh.positions(v, 1); };
  auto ideal = [&](int v) { return l.row_y[mesh.grid[v].row]; };
  auto col = [&](int v) { return std::abs(mesh.grid[v].col); };
  auto below_cut = [&](int v) { return mesh.grid[v].copy == Copy::kBelowCut; };
  auto mouth_corner = [&](int v) { return mesh.grid[v].row == l.mouth_row && col(v) == l.mouth_inner_col; };
  auto below_mouth = [&](int v) { return mesh.grid[v].row < l.mouth_row || (mesh.grid[v].row == l.mouth_row && below_cut(v)); };
  auto eye_corner = [&](int v) { return mesh.grid[v].row == l.eye_row && (col(v) == l.eye_inner_col || col(v) == l.eye_outer_col); };
  auto in_eye_cols = [&](int v) { return col(v) >= l.eye_inner_col && col(v) <= l.eye_outer_col; };
  auto ellipse = [&](int v, double cx, double rx, double cy, double ry) {
    const double dx = (ax(v) - cx) / rx, dy = (y(v) - cy) / ry;
    return dx * dx + dy * dy <= 1;
  };
  auto upper_lip = [&](int v) { return ax(v) <= kLipHalfWidth && !below_mouth(v) && ideal(v) <= kUpperLipTopY + 1e-9; };
  auto lower_lip = [&](int v) { return ax(v) <= kLipHalfWidth && (below_mouth(v) || mouth_corner(v)) && ideal(v) >= kLowerLipBottomY - 1e-9; };

  // Symmetric groups: predicates of |x|.
  const std::vector<std::pair<std::string_view, std::function<bool(int)>>> both = {
      {groups::kFace, [](int) { return true; }},
      {groups::kForehead, [&](int v) { return y(v) >= kForeheadBottomY || (ax(v) <= kGlabellaHalfWidth && y(v) >= kGlabellaBottomY); }},
      {groups::kNose, [&](int v) { return y(v) >= -0.050 && y(v) <= 0.010 && ax(v) <= std::min(0.023, 0.010 + 0.30 * (0.010 - y(v))); }},
      {groups::kUpperLip, upper_lip},
      {groups::kLowerLip, lower_lip},
      {groups::kMouth, [&](int v) { return upper_lip(v) || lower_lip(v) || ellipse(v, 0, 0.037, -0.068, 0.027); }},
      {groups::kJaw, [&](int v) { return below_mouth(v) && !mouth_corner(v) && y(v) <= -0.068 + kJawLineSlope * std::max(0.0, ax(v) - 0.025); }},
      {groups::kChin, [&](int v) { return below_mouth(v) && y(v) <= kChinTopY && ax(v) <= kChinHalfWidth; }},
  };
  // Left groups (x > 0); the right ones are their mirrors.
  const std::vector<std::pair<std::pair<std::string_view, std::string_view>, std::function<bool(int)>>> sided = {
      {{groups::kLeftBrow, groups::kRightBrow}, [&](int v) { return ellipse(v, 0.034, 0.031, 0.025, 0.016); }},
      {{groups::kLeftEye, groups::kRightEye}, [&](int v) { return ellipse(v, 0.031, 0.025, 0.0015, 0.017); }},
      {{groups::kLeftUpperLid, groups::kRightUpperLid},
       [&](int v) {
         if (!in_eye_cols(v)) return false;
         if (mesh.grid[v].row == l.eye_row) return !below_cut(v);
         return ideal(v) > 0 && ideal(v) <= kUpperLidHeight + 1e-9;
       }},
      {{groups::kLeftLowerLid, groups::kRightLowerLid},
       [&](int v) {
         if (!in_eye_cols(v)) return false;
         if (mesh.grid[v].row == l.eye_row) return below_cut(v) || eye_corner(v);
         return ideal(v) < 0 && ideal(v) >= -kLowerLidHeight - 1e-9;
       }},
      {{groups::kLeftCheek, groups::kRightCheek}, [&](int v) { return ax(v) >= 0.020 && y(v) >= -0.088 && y(v) <= -0.006; }},
  };
  for (const auto& [name, keep] : both) {
    std::vector<int>& g = m.groups[std::string(name)];
    for (int v = 0; v < n; ++v) {
      if (keep(v)) g.push_back(v);
    }
  }
  for (const auto& [names, keep] : sided) {
    std::vector<int>& left = m.groups[std::string(names.first)];
    std::vector<int>& right = m.groups[std::string(names.second)];
    for (int v = 0; v < n; ++v) {
      if (mesh.grid[v].col > 0 && keep(v)) left.push_back(v);
    }
    for (int v : left) right.push_back(mesh.mirror[v]);
    std::sort(right.begin(), right.end());
  }

  // The 68 points.
  const Picker pick{mesh};
  std::array<int, 68> ib{};
  ib.fill(-1);
  auto main_left = [&](int v) { return mesh.grid[v].col > 0 && !below_cut(v) && mesh.grid[v].row != l.mouth_row; };
  auto midline = [&](int v) { return mesh.grid[v].col == 0 && !below_cut(v) && mesh.grid[v].row != l.mouth_row; };
  // Jaw: the bottom row from the chin to the ear, at equal steps of its frontal arc length.
  std::vector<double> arc(l.half + 1, 0.0);
  for (int j = 1; j <= l.half; ++j) {
    const int a = mesh.vertex(0, j - 1), b = mesh.vertex(0, j);
    arc[j] = arc[j - 1] + std::hypot(x(b) - x(a), y(b) - y(a));
  }
  for (int k = 8; k <= 16; ++k) {
    const double target = arc[l.half] * (k - 8) / 8.0;
    int best = 0;
    for (int j = 1; j <= l.half; ++j) {
      if (std::abs(arc[j] - target) < std::abs(arc[best] - target)) best = j;
    }
    ib[k] = mesh.vertex(0, best);
  }
  // Brows, inner (22) to outer (26), along an arch.
  const double brow[5][2] = {{0.013, 0.020}, {0.023, 0.026}, {0.034, 0.028}, {0.045, 0.026}, {0.055, 0.019}};
  for (int k = 0; k < 5; ++k) ib[22 + k] = pick.nearest(brow[k][0], brow[k][1], main_left);
  // Nose: nasion (27: the deepest midline point between the eyes), the tip (30: the most
  // forward one), two between; the base.
  int nasion = -1, tip = -1;
  for (int v = 0; v < n; ++v) {
    if (!midline(v)) continue;
    const double z = mesh.positions(v, 2);
    if (y(v) > -0.006 && y(v) < 0.015 && (nasion < 0 || z < mesh.positions(nasion, 2))) nasion = v;
    if (y(v) > -0.045 && y(v) < -0.02 && (tip < 0 || z > mesh.positions(tip, 2))) tip = v;
  }
  ib[27] = nasion;
  ib[30] = tip;
  for (int k = 1; k <= 2; ++k) ib[27 + k] = pick.nearest(0, y(ib[27]) + (y(tip) - y(ib[27])) * k / 3.0, midline);
  ib[33] = pick.nearest(0, -0.046, midline);
  ib[34] = pick.nearest(0.008, -0.045, main_left);
  ib[35] = pick.nearest(0.016, -0.042, main_left);
  // Left eye: corners, then the lid margins at a third and two thirds from the inner corner.
  ib[42] = mesh.vertex(l.eye_row, l.eye_inner_col);
  ib[45] = mesh.vertex(l.eye_row, l.eye_outer_col);
  const double ex0 = x(ib[42]), ex1 = x(ib[45]);
  auto upper_margin = [&](int v) { return mesh.grid[v].row == l.eye_row && mesh.grid[v].col > 0 && !below_cut(v) && !eye_corner(v); };
  auto lower_margin = [&](int v) { return mesh.grid[v].row == l.eye_row && mesh.grid[v].col > 0 && below_cut(v); };
  ib[43] = pick.nearest(ex0 + (ex1 - ex0) / 3, 0.006, upper_margin);
  ib[44] = pick.nearest(ex0 + (ex1 - ex0) * 2 / 3, 0.006, upper_margin);
  ib[46] = pick.nearest(ex0 + (ex1 - ex0) * 2 / 3, -0.003, lower_margin);
  ib[47] = pick.nearest(ex0 + (ex1 - ex0) / 3, -0.003, lower_margin);
  // Mouth: outer corner (54), inner corner (64) where the cut ends, the vermilion borders and the
  // inner lip margins.
  ib[54] = mesh.vertex(l.mouth_row, l.mouth_outer_col);
  ib[64] = mesh.vertex(l.mouth_row, l.mouth_inner_col);
  ib[51] = pick.nearest(0, -0.0585, midline);
  ib[52] = pick.nearest(0.0065, -0.0575, main_left);
  ib[53] = pick.nearest(0.016, -0.0605, main_left);
  ib[57] = pick.nearest(0, -0.079, midline);
  ib[56] = pick.nearest(0.0085, -0.0775, main_left);
  ib[55] = pick.nearest(0.017, -0.074, main_left);
  ib[62] = mesh.vertex(l.mouth_row, 0, Copy::kMain);
  ib[66] = mesh.vertex(l.mouth_row, 0, Copy::kBelowCut);
  auto lip_margin = [&](bool lower) {
    return [&, lower](int v) {
      return mesh.grid[v].row == l.mouth_row && mesh.grid[v].col > 0 && below_cut(v) == lower && !mouth_corner(v) && col(v) < l.mouth_inner_col;
    };
  };
  const double lip_mid = x(ib[64]) / 2;
  ib[63] = pick.nearest(lip_mid, -0.068, lip_margin(false));
  ib[65] = pick.nearest(lip_mid, -0.068, lip_margin(true));
  for (const auto& [left, right] : kIbugPairs) ib[right] = mesh.mirror[ib[left]];
  m.ibug68.assign(ib.begin(), ib.end());
  m.chin_anchor = ib[8];
  return m;
}

}  // namespace avateer::face::default_face
