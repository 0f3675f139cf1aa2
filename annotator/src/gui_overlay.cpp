#include "gui_overlay.h"

#include <algorithm>
#include <opencv2/core.hpp>

#include "avateer/render/camera.h"

namespace avateer::annotator::gui {
namespace {

// Depths in the overlay's own orthographic range [0, 1] (eye z in [-1, 0]): the photo at the back,
// each face's camera depth mapped into [0.1, 0.9], nearest first.
constexpr float kPhotoDepth = 0.98f;

Eigen::Matrix4f window_projection(const View& v) {
  const float l = static_cast<float>(v.origin.x()), t = static_cast<float>(v.origin.y());
  return render::orthographic(l, l + static_cast<float>(v.size.x()), t + static_cast<float>(v.size.y()), t, 0.0f, 1.0f);
}

render::VertexPositions face_positions(const View& view, const OverlayFace& f) {
  const Eigen::MatrixX2d& lm = f.face->landmarks;
  const Eigen::Index n = lm.rows();
  const Eigen::MatrixX3d& cam = *f.camera_points;
  const double zmin = cam.col(2).minCoeff(), zmax = cam.col(2).maxCoeff();
  const double span = std::max(zmax - zmin, 1e-12);
  render::VertexPositions p(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d w = view.to_window(lm.row(i).transpose());
    const double depth = 0.1 + 0.8 * (zmax - cam(i, 2)) / span;  // 0.1 nearest
    p.row(i) << static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(-depth);
  }
  return p;
}

}  // namespace

const char* to_string(OverlayMode m) {
  switch (m) {
    case OverlayMode::kPoints: return "points";
    case OverlayMode::kWireframe: return "wireframe";
    case OverlayMode::kSurface: return "surface";
  }
  return "?";
}

void View::fit(int image_width, int image_height) {
  const double zx = size.x() / std::max(image_width, 1), zy = size.y() / std::max(image_height, 1);
  zoom = std::max(std::min(zx, zy), 1e-3);
  pan = 0.5 * (size - zoom * Eigen::Vector2d(image_width, image_height));
}

void View::zoom_at(const Eigen::Vector2d& window_point, double factor) {
  const Eigen::Vector2d image = to_image(window_point);
  zoom = std::clamp(zoom * factor, 1e-3, 1e3);
  pan += window_point - to_window(image);
}

Status Overlay::set_photo(const cv::Mat& bgr) {
  if (photo_.valid()) {
    if (Status s = device_->update_texture(photo_, bgr); !s) return s;
  } else {
    auto t = device_->create_texture(bgr, {.filter = render::TextureFilter::kLinear});
    if (!t) return t.error();
    photo_ = *t;
  }
  photo_w_ = bgr.cols;
  photo_h_ = bgr.rows;
  if (!quad_.valid()) {
    render::MeshData q;
    q.positions = render::VertexPositions::Zero(4, 3);
    q.uvs.resize(4, 2);
    q.uvs << 0, 0, 1, 0, 1, 1, 0, 1;
    q.indices = {0, 1, 2, 0, 2, 3};
    auto m = device_->create_mesh(q);
    if (!m) return m.error();
    quad_ = *m;
  }
  return Ok{};
}

void Overlay::clear_photo() {
  if (photo_.valid()) (void)device_->destroy(photo_);
  photo_ = {};
  photo_w_ = photo_h_ = 0;
}

Status Overlay::ensure_mesh(std::size_t k, int vertices, const Eigen::MatrixX3i& triangles) {
  while (surfaces_.size() <= k) {
    surfaces_.emplace_back();
    points_.emplace_back();
  }
  if (surfaces_[k].valid()) {
    auto info = device_->mesh_info(surfaces_[k]);
    if (info && info->vertices == vertices) return Ok{};
    (void)device_->destroy(surfaces_[k]);
    (void)device_->destroy(points_[k]);
  }
  render::MeshData s;
  s.positions = render::VertexPositions::Zero(vertices, 3);
  s.normals = render::VertexNormals::Zero(vertices, 3);
  s.normals.col(2).setOnes();
  s.indices.reserve(static_cast<std::size_t>(triangles.size()));
  for (Eigen::Index f = 0; f < triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) s.indices.push_back(static_cast<std::uint32_t>(triangles(f, c)));
  }
  auto surface = device_->create_mesh(s);
  if (!surface) return surface.error();
  render::MeshData p;
  p.positions = s.positions;
  p.colors = render::VertexColors::Ones(vertices, 4);
  p.primitive = render::Primitive::kPoints;
  auto points = device_->create_mesh(p);
  if (!points) return points.error();
  surfaces_[k] = *surface;
  points_[k] = *points;
  return Ok{};
}

Status Overlay::draw(const View& view, const std::vector<OverlayFace>& faces, const OverlayStyle& style, const std::vector<int>& selected, int hover,
                     const Eigen::MatrixX3i& triangles) {
  const Eigen::Matrix4f proj = window_projection(view);
  const double ps = view.pixel_scale;
  device_->set_viewport({static_cast<int>(view.origin.x() * ps), static_cast<int>(view.origin.y() * ps),
                         std::max(1, static_cast<int>(view.size.x() * ps)), std::max(1, static_cast<int>(view.size.y() * ps))});
  if (photo_.valid()) {
    render::VertexPositions q(4, 3);
    const Eigen::Vector2d a = view.to_window({-0.5, -0.5});
    const Eigen::Vector2d b = view.to_window({photo_w_ - 0.5, photo_h_ - 0.5});
    const float z = -kPhotoDepth;
    q << float(a.x()), float(a.y()), z, float(b.x()), float(a.y()), z, float(b.x()), float(b.y()), z, float(a.x()), float(b.y()), z;
    if (Status s = device_->update_positions(quad_, q); !s) return s;
    if (Status s = device_->draw(quad_, device_->builtin_program(render::BuiltinProgram::kTextured),
                                 {.mvp = proj, .texture = photo_, .depth_test = false, .depth_write = false});
        !s) {
      return s;
    }
  }
  // Lines and points a hair nearer than the surface they lie on, so the depth test keeps them.
  Eigen::Matrix4f nearer = Eigen::Matrix4f::Identity();
  nearer(2, 3) = -0.002f;
  const Eigen::Vector4f surface_color(0.86f, 0.74f, 0.64f, 1.0f), wire_color(0.35f, 1.0f, 0.45f, 1.0f);
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const OverlayFace& f = faces[k];
    const int n = static_cast<int>(f.face->landmarks.rows());
    if (Status s = ensure_mesh(k, n, triangles); !s) return s;
    const render::VertexPositions pos = face_positions(view, f);
    const render::VertexNormals normals = f.camera_normals->cast<float>();
    if (Status s = device_->update_positions(surfaces_[k], pos); !s) return s;
    if (Status s = device_->update_normals(surfaces_[k], normals); !s) return s;
    const float alpha = style.opacity * (f.active ? 1.0f : 0.5f);
    const auto lambert = device_->builtin_program(render::BuiltinProgram::kLambert);
    const auto unlit = device_->builtin_program(render::BuiltinProgram::kUnlitColor);
    if (style.mode == OverlayMode::kSurface) {
      Eigen::Vector4f c = surface_color;
      c.w() = alpha;
      if (Status s = device_->draw(surfaces_[k], lambert, {.mvp = proj, .color = c, .blend = true}); !s) return s;
    } else if (style.mode == OverlayMode::kWireframe) {
      // Depth only (alpha 0 leaves the photo as it is), then the edges in front of it: hidden lines go.
      if (Status s = device_->draw(surfaces_[k], lambert, {.mvp = proj, .color = Eigen::Vector4f::Zero(), .blend = true}); !s) return s;
      Eigen::Vector4f c = wire_color;
      c.w() = alpha;
      if (Status s = device_->draw(surfaces_[k], unlit,
                                   {.mvp = nearer * proj, .color = c, .fill = render::FillMode::kWireframe, .depth_write = false, .blend = true});
          !s) {
        return s;
      }
    } else {
      render::VertexColors colors(n, 4);
      for (int i = 0; i < n; ++i) {
        const bool vis = f.face->visible[static_cast<std::size_t>(i)];
        if (vis) {
          colors.row(i) << 0.3f, 1.0f, 0.4f, alpha;
        } else {
          colors.row(i) << 1.0f, 0.3f, 0.25f, style.show_hidden ? alpha : 0.0f;
        }
      }
      if (Status s = device_->update_positions(points_[k], pos); !s) return s;
      if (Status s = device_->update_colors(points_[k], colors); !s) return s;
      if (Status s = device_->draw(points_[k], unlit,
                                   {.mvp = proj, .point_size = style.point_size, .depth_test = false, .depth_write = false, .blend = true});
          !s) {
        return s;
      }
    }
    if (!f.active || (selected.empty() && hover < 0)) continue;
    // The selection (yellow) and the vertex under the mouse (white), over everything.
    std::vector<int> marks = selected;
    if (hover >= 0 && hover < n) marks.push_back(hover);
    render::MeshData m;
    const auto count = static_cast<Eigen::Index>(marks.size());
    m.positions.resize(count, 3);
    m.colors.resize(count, 4);
    m.primitive = render::Primitive::kPoints;
    for (std::size_t j = 0; j < marks.size(); ++j) {
      const int v = std::clamp(marks[j], 0, n - 1);
      m.positions.row(static_cast<Eigen::Index>(j)) = pos.row(v);
      m.positions(static_cast<Eigen::Index>(j), 2) = -0.05f;
      const bool is_hover = j + 1 == marks.size() && hover >= 0;
      m.colors.row(static_cast<Eigen::Index>(j)) << 1.0f, 1.0f, is_hover ? 1.0f : 0.1f, 1.0f;
    }
    if (marks_.valid() && marks_count_ == count) {
      if (Status s = device_->update_positions(marks_, m.positions); !s) return s;
      if (Status s = device_->update_colors(marks_, m.colors); !s) return s;
    } else {
      if (marks_.valid()) (void)device_->destroy(marks_);
      auto mesh = device_->create_mesh(m);
      if (!mesh) return mesh.error();
      marks_ = *mesh;
      marks_count_ = count;
    }
    if (Status s = device_->draw(marks_, unlit,
                                 {.mvp = proj, .point_size = std::max(5.0f, style.point_size + 3.0f), .depth_test = false, .depth_write = false});
        !s) {
      return s;
    }
  }
  return Ok{};
}

}  // namespace avateer::annotator::gui
