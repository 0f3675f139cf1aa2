// The one bilinear sample of a float image (private to asm-core): clamped to the image, pixel
// centres at integer coordinates. sample_bilinear (profile.h) and the search's inlined sampling
// loops (profile_sampling.cpp) both use it, so they give the same values.
#pragma once

#include <cstddef>

namespace avateer::asm_core::detail {

// `data` is row 0 of a w x h single-channel float image whose rows are `step` floats apart.
inline double bilinear_at(const float* data, std::size_t step, int w, int h, double x, double y) {
  if (x < 0) x = 0;
  if (y < 0) y = 0;
  if (x > w - 1) x = w - 1;
  if (y > h - 1) y = h - 1;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = x0 + 1 < w ? x0 + 1 : x0, y1 = y0 + 1 < h ? y0 + 1 : y0;
  const double fx = x - x0, fy = y - y0;
  const float* r0 = data + step * static_cast<std::size_t>(y0);
  const float* r1 = data + step * static_cast<std::size_t>(y1);
  const double top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const double bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

}  // namespace avateer::asm_core::detail
