#include "preview.h"

#include <Eigen/Geometry>
#include <cmath>

#include "avateer/render/camera.h"
#include "avateer/render/device.h"

namespace avateer::apps {

Result<cv::Mat> render_preview(const face::FaceTemplate& t, const PreviewOptions& o) {
  auto shape = face::evaluate_shape(t, o.weights);
  if (!shape) return shape.error();
  auto made = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = o.width, .height = o.height});
  if (!made) return made.error();
  render::Device& device = made.value();

  // The neutral face's bounding box frames the view for every expression, so previews compare.
  const Eigen::Vector3d lo = t.neutral.colwise().minCoeff(), hi = t.neutral.colwise().maxCoeff();
  const Eigen::Vector3d centre = (lo + hi) / 2;
  const double radius = (hi - lo).norm() / 2;
  render::MeshData mesh;
  mesh.positions = (shape->rowwise() - centre.transpose()).cast<float>();
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) mesh.indices.push_back(static_cast<std::uint32_t>(t.triangles(f, c)));
  }
  mesh.normals = render::compute_vertex_normals(mesh.positions, mesh.indices);
  auto handle = device.create_mesh(mesh);
  if (!handle) return handle.error();

  const double deg = M_PI / 180;
  const Eigen::Matrix3f r =
      (Eigen::AngleAxisd(o.yaw_deg * deg, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(o.pitch_deg * deg, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(o.roll_deg * deg, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix()
          .cast<float>();
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();
  model.topLeftCorner<3, 3>() = r;
  const float fovy = static_cast<float>(25 * deg);
  const float distance = static_cast<float>(radius / std::sin(fovy / 2) * 1.05);
  const Eigen::Matrix4f view = render::look_at({0, 0, distance}, {0, 0, 0}, {0, 1, 0});
  const Eigen::Matrix4f proj = render::perspective(fovy, static_cast<float>(o.width) / o.height, distance * 0.1f, distance * 3);
  const Eigen::Matrix4f model_view = view * model;

  if (Status s = device.clear({.color = {0.12f, 0.13f, 0.15f, 1}}); !s) return s.error();
  render::DrawParams p{.mvp = proj * model_view, .model_view = model_view, .color = {0.93f, 0.78f, 0.68f, 1}};
  if (Status s = device.draw(*handle, device.builtin_program(render::BuiltinProgram::kLambert), p); !s) return s.error();
  if (o.wireframe) {
    render::DrawParams w = p;
    w.fill = render::FillMode::kWireframe;
    w.color = {0.35f, 0.25f, 0.2f, 1};
    w.depth_test = false;
    if (Status s = device.draw(*handle, device.builtin_program(render::BuiltinProgram::kUnlitColor), w); !s) return s.error();
  }
  auto pixels = device.read_pixels(render::PixelFormat::kBgr);
  if (!pixels) return pixels.error();
  return pixels->clone();
}

}  // namespace avateer::apps
