// The annotator's canvas: the photo and the template drawn over it with render::Device, through a
// zoom-and-pan view.
//
// Coordinates:
//   image:  the photo's pixels, x right, y down, 0-based pixel centres (the annotation's);
//           the photo covers [-0.5, W - 0.5] x [-0.5, H - 0.5].
//   window: the window's framebuffer pixels, x right, y down, (0, 0) top-left.
//   window = canvas.origin + pan + zoom * (image + 0.5)
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "avateer/data_schema/annotation.h"
#include "avateer/render/device.h"

namespace avateer::annotator::gui {

struct View {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // the canvas's top-left, window pixels
  Eigen::Vector2d size = Eigen::Vector2d(1, 1);      // the canvas's size, window pixels
  double zoom = 1;                                   // window pixels per image pixel
  Eigen::Vector2d pan = Eigen::Vector2d::Zero();     // window pixels
  double pixel_scale = 1;                            // framebuffer pixels per window pixel (HiDPI); only the viewport uses it

  Eigen::Vector2d to_window(const Eigen::Vector2d& image) const { return origin + pan + zoom * (image + Eigen::Vector2d::Constant(0.5)); }
  Eigen::Vector2d to_image(const Eigen::Vector2d& window) const { return (window - origin - pan) / zoom - Eigen::Vector2d::Constant(0.5); }
  // Zoom and pan so the whole image fits the canvas, centred.
  void fit(int image_width, int image_height);
  // Zooms by `factor` keeping the image point under `window_point` where it is.
  void zoom_at(const Eigen::Vector2d& window_point, double factor);
};

enum class OverlayMode { kPoints, kWireframe, kSurface };
const char* to_string(OverlayMode m);

struct OverlayStyle {
  OverlayMode mode = OverlayMode::kWireframe;
  float opacity = 0.6f;      // in [0, 1]
  float point_size = 3.0f;   // pixels
  bool show_hidden = false;  // draw vertices the pose hides (in points mode)
};

// One face to draw: its posed landmarks and camera-space points (for depth and shading), all
// owned by the caller and valid through draw().
struct OverlayFace {
  const schema::AnnotatedFace* face = nullptr;
  const Eigen::MatrixX3d* camera_points = nullptr;   // N x 3
  const Eigen::MatrixX3d* camera_normals = nullptr;  // N x 3
  bool active = true;                                // the face being edited (others are drawn dimmed)
};

// Owns the GPU resources of the canvas: the photo's texture and a mesh per face.
class Overlay {
 public:
  explicit Overlay(render::Device* device) : device_(device) {}
  Status set_photo(const cv::Mat& bgr);
  void clear_photo();  // no photo under the faces (e.g. after one failed to load)
  // Draws the photo and every face into the canvas's viewport. `selected` vertices (of the active
  // face) are drawn large and yellow, `hover` (if >= 0) white.
  Status draw(const View& view, const std::vector<OverlayFace>& faces, const OverlayStyle& style, const std::vector<int>& selected, int hover,
              const Eigen::MatrixX3i& triangles);

 private:
  Status ensure_mesh(std::size_t k, int vertices, const Eigen::MatrixX3i& triangles);
  render::Device* device_;
  render::TextureHandle photo_;
  render::MeshHandle quad_;
  int photo_w_ = 0, photo_h_ = 0;
  std::vector<render::MeshHandle> surfaces_;  // per face: triangles
  std::vector<render::MeshHandle> points_;    // per face: points
  render::MeshHandle marks_;                  // selected / hovered vertices
  std::int64_t marks_count_ = 0;              // its vertices (remade only when the count changes)
};

}  // namespace avateer::annotator::gui
