// The construction of the default template (default_template.h), shared by its source files:
// default_template_mesh.cpp (the surface and its triangles), default_template_groups.cpp (groups,
// symmetry, ibug68, chin anchor) and default_template.cpp (assembly).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avateer/data_schema/template_manifest.h"

namespace avateer::face::default_face {

// The vertex of a grid node: every node has a main vertex; the nodes strictly inside a cut (the
// eye openings, the mouth) have a second one, the margin BELOW the cut (lower lid, lower lip),
// while the main vertex is the margin above it.
enum class Copy { kMain, kBelowCut };

struct GridVertex {
  int row = 0;  // 0 = the chin row (the bottom boundary, the jaw line) .. rows - 1 = forehead top
  int col = 0;  // -half .. half; 0 is the midline, positive columns on the face's left (+X)
  Copy copy = Copy::kMain;
};

// Where the landmark levels fell on the grid.
struct Layout {
  std::vector<double> row_y;      // the rows' heights on the midline, bottom to top (metres)
  std::vector<double> col_angle;  // angle of columns 0..half around the head (0 front, pi/2 ear)
  int half = 0;                   // columns run -half..half
  int eye_row = 0;                // the row the eye openings are cut along
  int mouth_row = 0;              // the row the mouth is cut along
  int eye_inner_col = 0;          // the eye corners (on the +X side; mirrored on -X)
  int eye_outer_col = 0;
  int mouth_inner_col = 0;  // where the mouth cut ends (iBUG 60/64, inner lip corner)
  int mouth_outer_col = 0;  // the outer lip corner (iBUG 48/54)
  int rows() const { return static_cast<int>(row_y.size()); }
  int cols() const { return 2 * half + 1; }
};

struct Mesh {
  Layout layout;
  Eigen::MatrixX3d positions;    // N x 3, metres
  Eigen::MatrixX3i triangles;    // F x 3, counter-clockwise from outside
  std::vector<GridVertex> grid;  // N: where each vertex comes from
  std::vector<int> mirror;       // N: the vertex at (row, -col) with the same copy
  // -1 when the node has no such vertex (a kBelowCut copy outside the cuts).
  int vertex(int row, int col, Copy copy = Copy::kMain) const;
  std::vector<int> index;  // rows x cols x 2 lookup behind vertex()
};

// requires: density in [0.5, 3].
Mesh build_mesh(double density);

// True when node (row, col) lies strictly inside the eye or mouth cut (it then has two vertices).
bool inside_cut(const Layout& layout, int row, int col);

// The manifest of the neutral mesh: id, mesh file, units, groups, symmetry, ibug68, chin anchor
// (no blendshapes).
schema::TemplateManifest build_manifest(const Mesh& mesh);

}  // namespace avateer::face::default_face
