// Helpers shared by the render tests: simple meshes in clip space and pixel access.
#pragma once

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <string>

#include "avateer/render/device.h"

namespace avateer::render::testing {

// An axis-aligned rectangle in NDC (draw it with the identity mvp) at depth z, two CCW triangles.
// uvs put (0, 0) at the top-left corner (x0, y1) and (1, 1) at the bottom-right (x1, y0); every
// normal is (0, 0, 1).
inline MeshData rect(float x0, float y0, float x1, float y1, float z = 0.0f) {
  MeshData m;
  m.positions.resize(4, 3);
  m.positions << x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z;
  m.uvs.resize(4, 2);
  m.uvs << 0, 1, 1, 1, 1, 0, 0, 0;
  m.normals.resize(4, 3);
  m.normals.rowwise() = Eigen::RowVector3f(0, 0, 1);
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

// One triangle covering exactly the top half of clip space (y in [0, 1], all x) and nothing else.
inline MeshData top_half_triangle() {
  MeshData m;
  m.positions.resize(3, 3);
  m.positions << -1, 0, 0, 3, 0, 0, -1, 4, 0;
  return m;
}

// RGBA in [0, 1] from 8-bit values, so that expected bytes are exact.
inline Eigen::Vector4f rgba8(int r, int g, int b, int a = 255) { return Eigen::Vector4f(r / 255.0f, g / 255.0f, b / 255.0f, a / 255.0f); }

// The pixel at column x, row y (row 0 at the top) of a CV_8UC4 image, as "B G R A" for messages.
inline std::string bgra_at(const cv::Mat& image, int x, int y) {
  const cv::Vec4b p = image.at<cv::Vec4b>(y, x);
  return std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + " " + std::to_string(p[3]);
}

inline std::string bgra(int b, int g, int r, int a = 255) {
  return std::to_string(b) + " " + std::to_string(g) + " " + std::to_string(r) + " " + std::to_string(a);
}

// Expects every pixel of rows [row0, row1) of a CV_8UC4 image to equal "B G R A".
inline void expect_rows(const cv::Mat& image, int row0, int row1, const std::string& expected) {
  for (int y = row0; y < row1; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (bgra_at(image, x, y) != expected) {
        ADD_FAILURE() << "pixel (x " << x << ", row " << y << ") is " << bgra_at(image, x, y) << ", expected " << expected;
        return;
      }
    }
  }
}

}  // namespace avateer::render::testing
