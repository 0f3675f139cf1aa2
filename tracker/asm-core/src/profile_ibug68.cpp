// The iBUG 68-point landmark table: mirror partners and contour neighbours (profile.h).
#include "avateer/asm_core/profile.h"

namespace avateer::asm_core {

std::vector<int> ibug68_mirror() {
  std::vector<int> m(68);
  for (int i = 0; i < 68; ++i) m[static_cast<std::size_t>(i)] = i;
  auto pair = [&m](int a, int b) {
    m[static_cast<std::size_t>(a)] = b;
    m[static_cast<std::size_t>(b)] = a;
  };
  for (int i = 0; i < 8; ++i) pair(i, 16 - i);       // jaw
  for (int i = 0; i < 5; ++i) pair(17 + i, 26 - i);  // brows
  pair(31, 35);                                      // nostrils
  pair(32, 34);
  pair(36, 45);  // eyes
  pair(37, 44);
  pair(38, 43);
  pair(39, 42);
  pair(40, 47);
  pair(41, 46);
  pair(48, 54);  // outer lips
  pair(49, 53);
  pair(50, 52);
  pair(55, 59);
  pair(56, 58);
  pair(60, 64);  // inner lips
  pair(61, 63);
  pair(65, 67);
  return m;
}

std::vector<std::array<int, 2>> ibug68_neighbours() {
  std::vector<std::array<int, 2>> nb(68);
  auto chain = [&nb](int first, int last) {
    for (int i = first; i <= last; ++i) {
      nb[static_cast<std::size_t>(i)] = {i == first ? i : i - 1, i == last ? i : i + 1};
    }
  };
  auto loop = [&nb](int first, int last) {
    for (int i = first; i <= last; ++i) {
      nb[static_cast<std::size_t>(i)] = {i == first ? last : i - 1, i == last ? first : i + 1};
    }
  };
  chain(0, 16);   // jaw
  chain(17, 21);  // right brow (the subject's)
  chain(22, 26);  // left brow
  chain(27, 30);  // nose bridge
  chain(31, 35);  // nostrils
  loop(36, 41);   // eyes
  loop(42, 47);
  loop(48, 59);  // outer lips
  loop(60, 67);  // inner lips
  return nb;
}

LandmarkInfo ibug68_landmark_info() {
  LandmarkInfo info;
  info.mirror = ibug68_mirror();
  info.neighbours = ibug68_neighbours();
  info.model_normals = Eigen::MatrixX2d::Zero(68, 2);
  info.weights = Eigen::VectorXd::Ones(68);
  return info;
}

}  // namespace avateer::asm_core
