// The default template drawn with OpenGL (EGL surfaceless, Lambert): basic facts of the picture
// that hold however the face is shaded. Skips when no OpenGL context can be made.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "avateer/blendshapes/default_template.h"
#include "avateer/render/camera.h"
#include "avateer/render/device.h"

namespace avateer::face {
namespace {

constexpr int kWidth = 256;
constexpr int kHeight = 320;
const Eigen::Vector4f kBackground(0.0f, 0.0f, 0.0f, 1.0f);

class DefaultTemplateGl : public ::testing::Test {
 protected:
  void SetUp() override {
    auto made = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = kWidth, .height = kHeight});
    if (!made) {
      if (made.error().kind() == ErrorKind::kUnsupported) GTEST_SKIP() << "no OpenGL context: " << made.error().message();
      FAIL() << made.error().message();
    }
    device_.emplace(std::move(made.value()));
    view_ = render::look_at({0, -0.02f, 0.6f}, {0, -0.02f, 0.05f}, {0, 1, 0});
    proj_ = render::perspective(0.42f, static_cast<float>(kWidth) / kHeight, 0.1f, 2.0f);
  }

  // The gray level (0..255) of the face drawn in `vertices`, as a CV_8UC1 image.
  cv::Mat draw(const Eigen::MatrixX3d& vertices) {
    render::MeshData m;
    m.positions = vertices.cast<float>();
    for (Eigen::Index f = 0; f < t_.triangles.rows(); ++f) {
      for (int c = 0; c < 3; ++c) m.indices.push_back(static_cast<std::uint32_t>(t_.triangles(f, c)));
    }
    m.normals = render::compute_vertex_normals(m.positions, m.indices);
    auto mesh = device_->create_mesh(m);
    EXPECT_TRUE(mesh) << mesh.error().message();
    EXPECT_TRUE(device_->clear({.color = kBackground}));
    render::DrawParams p;
    p.mvp = proj_ * view_;
    p.model_view = view_;
    const Status drawn = device_->draw(*mesh, device_->builtin_program(render::BuiltinProgram::kLambert), p);
    EXPECT_TRUE(drawn) << drawn.error().message();
    auto bgr = device_->read_pixels(render::PixelFormat::kBgr);
    EXPECT_TRUE(bgr) << bgr.error().message();
    EXPECT_TRUE(device_->destroy(*mesh));
    cv::Mat gray(kHeight, kWidth, CV_8UC1);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const cv::Vec3b c = bgr->at<cv::Vec3b>(y, x);
        gray.at<unsigned char>(y, x) = static_cast<unsigned char>((c[0] + c[1] + c[2]) / 3);
      }
    }
    return gray;
  }

  // The pixel (column, row) where a template point lands.
  cv::Point pixel(const Eigen::Vector3d& p) const {
    const Eigen::Vector4f clip =
        proj_ * view_ * Eigen::Vector4f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 1.0f);
    const float nx = clip.x() / clip.w(), ny = clip.y() / clip.w();
    return {static_cast<int>(std::floor((nx + 1) / 2 * kWidth)), static_cast<int>(std::floor((1 - ny) / 2 * kHeight))};
  }
  int gray_at(const cv::Mat& g, const Eigen::Vector3d& p) const {
    const cv::Point q = pixel(p);
    return g.at<unsigned char>(q.y, q.x);
  }
  Eigen::Vector3d ib(const Eigen::MatrixX3d& v, int k) const { return v.row(t_.manifest.ibug68[k]).transpose(); }

  const FaceTemplate t_ = generate_default_template();
  std::optional<render::Device> device_;
  Eigen::Matrix4f view_, proj_;
};

TEST_F(DefaultTemplateGl, TheFaceFillsTheMiddleAndIsSymmetric) {
  const cv::Mat g = draw(t_.neutral);
  EXPECT_GT(g.at<unsigned char>(kHeight / 2, kWidth / 2), 40);  // the face covers the centre
  EXPECT_EQ(g.at<unsigned char>(2, 2), 0);                      // and not the corners
  // The silhouette is mirror-symmetric about the centre column (the shading is not: the light
  // comes from the upper right).
  int covered = 0, asymmetric = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const bool a = g.at<unsigned char>(y, x) > 0, b = g.at<unsigned char>(y, kWidth - 1 - x) > 0;
      covered += a ? 1 : 0;
      asymmetric += a != b ? 1 : 0;
    }
  }
  EXPECT_GT(covered, kWidth * kHeight / 4);
  EXPECT_LT(asymmetric, covered / 100);
}

TEST_F(DefaultTemplateGl, EyesAreOpeningsThatABlinkCloses) {
  const cv::Mat open = draw(t_.neutral);
  for (const auto& [outer, inner] : {std::pair{36, 39}, std::pair{45, 42}}) {
    const Eigen::Vector3d centre = (ib(t_.neutral, outer) + ib(t_.neutral, inner)) / 2 + Eigen::Vector3d(0, 0.001, 0);
    const Eigen::Vector3d cheek = centre + Eigen::Vector3d(0, -0.025, 0.01);
    EXPECT_LT(gray_at(open, centre), 10) << "eye " << outer << " should show the background through its opening";
    EXPECT_GT(gray_at(open, cheek), gray_at(open, centre) + 30) << "eye " << outer;
  }
  const Eigen::MatrixX3d shut = evaluate_shape(t_, {{"AU43", 1.0}}).value();
  const cv::Mat closed = draw(shut);
  for (const auto& [outer, inner] : {std::pair{36, 39}, std::pair{45, 42}}) {
    const Eigen::Vector3d centre = (ib(t_.neutral, outer) + ib(t_.neutral, inner)) / 2 + Eigen::Vector3d(0, 0.001, 0.003);
    EXPECT_GT(gray_at(closed, centre), 40) << "eye " << outer << " should be covered by its lids";
  }
}

TEST_F(DefaultTemplateGl, JawDropOpensTheMouth) {
  const Eigen::MatrixX3d open = evaluate_shape(t_, {{"AU26", 1.0}}).value();
  const Eigen::Vector3d mouth = (ib(open, 62) + ib(open, 66)) / 2;  // the middle of the opened mouth
  EXPECT_LT(gray_at(draw(open), mouth), 10);
  EXPECT_GT(gray_at(draw(t_.neutral), mouth), 40);  // at rest the lower lip is there
}

}  // namespace
}  // namespace avateer::face
