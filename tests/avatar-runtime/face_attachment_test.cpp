// The live face on an avatar (face_attachment.h). Built twice: without AVATEER_FACE_GL the CPU
// rules (placement and scale, the head's rotation, Algorithm 2's frontal property, texture
// pairing by sequence, errors), label unit; with it, the face rendered offscreen (EGL) on the
// capsule man, label gl: the texture's colour appears around the projected chin anchor.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "avateer/avatar_runtime/face_attachment.h"
#include "avateer/avatar_runtime/scene.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/projection.h"

namespace avateer::avatar {
namespace {

std::shared_ptr<const face::FaceTemplate> default_template() {
  static const auto t = std::make_shared<const face::FaceTemplate>(face::generate_default_template({.blendshapes = false}));
  return t;
}

// The default template seen frontally by a weak-perspective camera (1,500 px per metre) in a
// 640 x 480 frame: the synthetic landmarks of a face looking at its camera.
schema::FaceFrame frontal_face(std::uint64_t sequence, double shift_px = 0) {
  const face::FaceTemplate& t = *default_template();
  schema::Camera cam;
  cam.model = schema::CameraModel::kWeakPerspective;
  cam.focal_px = 1500;
  cam.principal_px = {320 + shift_px, 250};
  schema::FaceFrame f;
  f.user = "u";
  f.sequence = sequence;
  f.image_width = 640;
  f.image_height = 480;
  f.template_id = t.manifest.id;
  f.landmarks = face::project(t.neutral, schema::Pose{}, cam).pixels;
  return f;
}

schema::TextureFrame solid_texture(std::uint64_t face_sequence, const cv::Scalar& bgr) {
  const cv::Mat image(480, 640, CV_8UC3, bgr);
  std::vector<std::uint8_t> jpeg;
  EXPECT_TRUE(cv::imencode(".jpg", image, jpeg));
  return {"u", face_sequence, jpeg};
}

#ifndef AVATEER_FACE_GL

const Avatar& capsule() {
  static const Avatar a = capsule_man_avatar();
  return a;
}

TEST(FacePlacement, PutsTheTemplatesChinOnTheAvatarsChinAtTheScaleRule) {
  const face::FaceTemplate& t = *default_template();
  const Avatar& a = capsule();
  const AvatarPose bind = bind_pose(a);
  const FacePlacement p = face_placement(a, bind, t);
  const float head = avatar_head_height(a);
  const float face_height = static_cast<float>(t.neutral.col(1).maxCoeff() - t.neutral.col(1).minCoeff());
  EXPECT_GT(head, 0.15f);
  EXPECT_NEAR(p.scale, kFaceHeightFraction * head / face_height, 1e-6f);
  EXPECT_FLOAT_EQ(face_scale(a, t), p.scale);
  // The chin-anchor vertex lands on the avatar's chin anchor.
  const Eigen::Vector3f chin = t.neutral.row(static_cast<Eigen::Index>(*t.manifest.chin_anchor)).transpose().cast<float>();
  const Eigen::Vector3f placed = (p.template_to_avatar * chin.homogeneous()).head<3>();
  EXPECT_TRUE(placed.isApprox(bind.chin_anchor.topRightCorner<3, 1>(), 1e-5f)) << placed.transpose();
  // In the bind pose the template's axes are the avatar's: the face's top is straight above the
  // chin, by the fraction of the head, and the nose points +Z.
  const Eigen::Matrix3f linear = p.template_to_avatar.topLeftCorner<3, 3>();
  EXPECT_TRUE(linear.isApprox(p.scale * Eigen::Matrix3f::Identity(), 1e-5f));
  const float top = (p.template_to_avatar * Eigen::Vector4f(0, static_cast<float>(t.neutral.col(1).maxCoeff()), 0, 1)).y();
  EXPECT_NEAR(top - placed.y(), kFaceHeightFraction * head, 1e-4f);
}

TEST(FacePlacement, TurnsWithTheHead) {
  const face::FaceTemplate& t = *default_template();
  const Avatar& a = capsule();
  RetargetedPose still;
  for (auto& q : still.global) q.setIdentity();
  for (auto& q : still.local) q.setIdentity();
  for (auto& x : still.positions) x.setZero();
  const Eigen::Quaternionf turn(Eigen::AngleAxisf(0.5f, Eigen::Vector3f::UnitY()));
  const AvatarPose posed = pose_avatar(a, still, turn);
  const FacePlacement p = face_placement(a, posed, t);
  const Eigen::Vector3f forward = p.template_to_avatar.topLeftCorner<3, 3>() * Eigen::Vector3f::UnitZ() / p.scale;
  EXPECT_TRUE(forward.isApprox(turn * Eigen::Vector3f::UnitZ(), 1e-4f)) << forward.transpose();
  // The forward offset moves the face along the head's forward direction.
  FaceAttachmentOptions o;
  o.forward_offset = 0.02f;
  const FacePlacement q = face_placement(a, posed, t, o);
  const Eigen::Vector3f moved = q.template_to_avatar.topRightCorner<3, 1>() - p.template_to_avatar.topRightCorner<3, 1>();
  EXPECT_TRUE(moved.isApprox(0.02f * forward, 1e-4f));
}

TEST(FacePlacement, ClearsTheAvatarsOwnHead) {
  const face::FaceTemplate& t = *default_template();
  // The capsule man's face is in front of its head sphere already.
  EXPECT_EQ(head_clearance(capsule(), t), 0.0f);
  // An avatar whose chin anchor sits 5 cm further back, inside its head: the face comes forward
  // out of it (by less than 5 cm: it was 2 cm in front of the sphere).
  Avatar sunk = capsule_man_avatar();
  sunk.chin_anchor_bind(2, 3) -= 0.05f;
  const float c = head_clearance(sunk, t);
  EXPECT_GT(c, 0.02f);
  EXPECT_LT(c, 0.05f);
  EXPECT_EQ(head_clearance(sunk, t, {.fit_to_head = false}), c) << "the free function measures; the option is the attachment's";
  auto face = FaceAttachment::create(default_template()).value();
  EXPECT_EQ(face.clearance(sunk), c);
  EXPECT_EQ(FaceAttachment::create(default_template(), {.fit_to_head = false}).value().clearance(sunk), 0.0f);
  ASSERT_TRUE(face.set_face(frontal_face(0)));
  const AvatarPose bind = bind_pose(sunk);
  const render::VertexPositions v = face.placed_vertices(face_placement(sunk, bind, t, {}, c));
  // The contract: each head vertex over the face's central part lies behind the face vertex nearest
  // to it in x-y (within 5% of the face's height) by 2% of the face's height.
  const double mid = (t.neutral.col(0).maxCoeff() + t.neutral.col(0).minCoeff()) / 2,
               width = t.neutral.col(0).maxCoeff() - t.neutral.col(0).minCoeff();
  const float height = static_cast<float>(t.neutral.col(1).maxCoeff() - t.neutral.col(1).minCoeff()) * face_scale(sunk, t);
  std::vector<Eigen::Index> central_rows;
  Eigen::AlignedBox2f footprint;
  footprint.setEmpty();
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    if (std::abs(t.neutral(i, 0) - mid) >= 0.3 * width) continue;
    central_rows.push_back(i);
    footprint.extend(Eigen::Vector2f(v(i, 0), v(i, 1)));
  }
  const SkinnedPart& part = sunk.parts[0];
  const int head = static_cast<int>(schema::SkeletonJoint::kHead);
  int checked = 0;
  for (Eigen::Index h = 0; h < part.positions.rows(); ++h) {
    if (part.joints(h, 0) != head || part.weights(h, 0) != 1.0f) continue;
    const Eigen::Vector2f xy = part.positions.row(h).head<2>().transpose();
    if (!footprint.contains(xy)) continue;
    float best = 1e9f;
    Eigen::Index nearest = -1;
    for (Eigen::Index i : central_rows) {
      const float d = (Eigen::Vector2f(v(i, 0), v(i, 1)) - xy).norm();
      if (d < best) {
        best = d;
        nearest = i;
      }
    }
    if (best > 0.05f * height) continue;
    ++checked;
    EXPECT_GE(v(nearest, 2), part.positions(h, 2) + 0.02f * height - 1e-5f) << "head vertex " << h;
  }
  EXPECT_GT(checked, 10);
  const int central = static_cast<int>(central_rows.size());
  EXPECT_GT(central, 100);
}

TEST(FaceAttachment, AFrontalFaceRebuildsToTheNeutralAtTheChin) {
  auto made = FaceAttachment::create(default_template());
  ASSERT_TRUE(made) << made.error().message();
  FaceAttachment& face = *made;
  EXPECT_FALSE(face.visible());
  ASSERT_TRUE(face.set_face(frontal_face(0, 37)));  // anywhere in the image: Algorithm 2 aligns it
  ASSERT_TRUE(face.visible());
  const face::FaceTemplate& t = *default_template();
  ASSERT_TRUE(face.reconstructed()->vertices.isApprox(t.neutral, 1e-6));
  const FacePlacement p = face_placement(capsule(), bind_pose(capsule()), t);
  const render::VertexPositions v = face.placed_vertices(p);
  ASSERT_EQ(v.rows(), t.vertex_count());
  const Eigen::Vector3f chin = v.row(static_cast<Eigen::Index>(*t.manifest.chin_anchor)).transpose();
  EXPECT_TRUE(chin.isApprox(capsule().chin_anchor_bind.topRightCorner<3, 1>(), 1e-4f));
  // Texture coordinates in render's convention (v down): the forehead (top of the image) near v = 0.
  const render::VertexUvs& uv = face.texcoords();
  ASSERT_EQ(uv.rows(), t.vertex_count());
  Eigen::Index top = 0;
  t.neutral.col(1).maxCoeff(&top);
  EXPECT_LT(uv(top, 1), uv(static_cast<Eigen::Index>(*t.manifest.chin_anchor), 1));
  // A frame without a face hides it; a face comes back with the next.
  schema::FaceFrame none = frontal_face(1);
  none.landmarks.resize(0, 2);
  ASSERT_TRUE(face.set_face(none));
  EXPECT_FALSE(face.visible());
  EXPECT_EQ(face.placed_vertices(p).rows(), 0);
  ASSERT_TRUE(face.set_face(frontal_face(2)));
  EXPECT_TRUE(face.visible());
}

TEST(FaceAttachment, PairsEachTextureWithItsOwnFaceFramesCoordinates) {
  FaceAttachment face = FaceAttachment::create(default_template()).value();
  ASSERT_TRUE(face.set_face(frontal_face(5, 0)));
  const render::VertexUvs uv5 = face.texcoords();
  ASSERT_TRUE(face.set_face(frontal_face(6, 40)));
  ASSERT_TRUE(face.set_texture(solid_texture(5, {0, 200, 0})));
  EXPECT_FALSE(face.texture_image().empty());
  EXPECT_TRUE(face.texcoords().isApprox(uv5)) << "the texture of frame 5 with frame 5's coordinates";
  // A texture before its face frame waits for it.
  ASSERT_TRUE(face.set_texture(solid_texture(7, {200, 0, 0})));
  EXPECT_TRUE(face.texcoords().isApprox(uv5));
  ASSERT_TRUE(face.set_face(frontal_face(7, -30)));
  const render::VertexUvs uv7 = face.texcoords();
  EXPECT_FALSE(uv7.isApprox(uv5));
  EXPECT_GT(face.texture_image().at<cv::Vec3b>(10, 10)[0], 150);  // the blue one now
  // A texture whose face frame never comes is used once a frame two sequences later arrives.
  ASSERT_TRUE(face.set_texture(solid_texture(9, {0, 0, 200})));
  ASSERT_TRUE(face.set_face(frontal_face(11, 10)));
  EXPECT_GT(face.texture_image().at<cv::Vec3b>(10, 10)[2], 150);
}

TEST(FaceAttachment, RefusesWhatItCannotUseNamingIt) {
  EXPECT_FALSE(FaceAttachment::create(nullptr));
  face::FaceTemplate no_chin = *default_template();
  no_chin.manifest.chin_anchor.reset();
  auto bad = FaceAttachment::create(std::make_shared<const face::FaceTemplate>(no_chin));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().source(), "FaceAttachment");
  auto zero = FaceAttachment::create(default_template(), {.face_height_fraction = 0});
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().field(), "options.face_height_fraction");

  FaceAttachment face = FaceAttachment::create(default_template()).value();
  schema::TextureFrame junk{"u", 3, {1, 2, 3, 4}};
  Status s = face.set_texture(junk);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::kParse);
  EXPECT_EQ(s.error().source(), "TextureFrame u #3");
  EXPECT_FALSE(face.set_texture({"u", 4, {}}));
  schema::FaceFrame wrong = frontal_face(8);
  wrong.landmarks.conservativeResize(10, 2);
  Status w = face.set_face(wrong);
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().source(), "FaceFrame u #8");
  EXPECT_FALSE(face.visible());  // the failed frame changed nothing
}

#else  // AVATEER_FACE_GL

class FaceGl : public ::testing::Test {
 protected:
  void SetUp() override {
    auto made = render::Device::create({.backend = render::Backend::kEglSurfaceless, .width = kWidth, .height = kHeight});
    if (!made) {
      if (made.error().kind() == ErrorKind::kUnsupported) GTEST_SKIP() << "no EGL surfaceless context here: " << made.error().message();
      FAIL() << made.error().message();
    }
    device_.emplace(std::move(made).value());
  }
  static constexpr int kWidth = 320, kHeight = 240;
  std::optional<render::Device> device_;
};

// Pixels whose green clearly dominates (the texture's colour) in a square around (x, y).
int green_pixels(const cv::Mat& bgr, int x, int y, int half) {
  int n = 0;
  for (int r = std::max(0, y - half); r < std::min(bgr.rows, y + half); ++r) {
    for (int c = std::max(0, x - half); c < std::min(bgr.cols, x + half); ++c) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      if (p[1] > 90 && p[1] > p[0] + 50 && p[1] > p[2] + 50) ++n;
    }
  }
  return n;
}

TEST_F(FaceGl, TheTexturedFaceAppearsAtTheProjectedChinAnchor) {
  auto avatar = std::make_shared<const Avatar>(capsule_man_avatar());
  AvatarScene scene;
  ASSERT_TRUE(scene.add_user("u", avatar));
  ASSERT_TRUE(scene.set_face_template("u", default_template()));
  ASSERT_TRUE(scene.set_face("u", frontal_face(0), 0));
  scene.update(0);
  // A camera on the head: a box from the chin to the top of the head.
  const Eigen::Vector3f chin = avatar->chin_anchor_bind.topRightCorner<3, 1>();
  const Eigen::AlignedBox3f head(chin - Eigen::Vector3f(0.15f, 0.05f, 0.1f),
                                 Eigen::Vector3f(chin.x() + 0.15f, avatar->bind_bounds.max().y(), chin.z()));
  const SceneCamera cam = frame_box(head, static_cast<float>(kWidth) / kHeight);
  // Before any texture: the face in its plain colour, no green anywhere.
  ASSERT_TRUE(scene.draw(*device_, cam));
  EXPECT_EQ(scene.last_draw().faces, 1u);
  cv::Mat plain = device_->read_pixels(render::PixelFormat::kBgr).value();
  EXPECT_EQ(green_pixels(plain, kWidth / 2, kHeight / 2, kWidth), 0);
  // A green texture: green around where the face's centre projects, just above the chin anchor.
  ASSERT_TRUE(scene.set_texture("u", solid_texture(0, {30, 200, 30})));
  ASSERT_TRUE(scene.draw(*device_, cam));
  cv::Mat shot = device_->read_pixels(render::PixelFormat::kBgr).value();
  const auto& face = *scene.user("u")->face_attachment;
  const render::VertexPositions placed = face.placed_vertices(face_placement(*avatar, scene.user("u")->pose, face.face_template()));
  const Eigen::Vector3f centre = placed.colwise().mean().transpose() + scene.user("u")->offset;
  const Eigen::Vector3f anchor = chin + scene.user("u")->offset;
  auto to_pixel = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector4f clip = cam.projection * cam.view * p.homogeneous();
    const Eigen::Vector2f ndc = clip.head<2>() / clip.w();
    return Eigen::Vector2i(static_cast<int>((ndc.x() + 1) / 2 * kWidth), static_cast<int>((1 - ndc.y()) / 2 * kHeight));
  };
  const Eigen::Vector2i c = to_pixel(centre), a = to_pixel(anchor);
  EXPECT_LT(c.y(), a.y()) << "the face's centre is above its chin";
  const int green_at_face = green_pixels(shot, c.x(), c.y(), 20);
  EXPECT_GT(green_at_face, 20 * 20) << "around (" << c.x() << ", " << c.y() << ")";
  EXPECT_GT(green_pixels(shot, a.x(), a.y() - 6, 6), 0) << "just above the chin anchor (" << a.x() << ", " << a.y() << ")";
  // Far from the head (the picture's corners) nothing is green.
  EXPECT_EQ(green_pixels(shot, 10, kHeight - 10, 10), 0);
  if (::testing::Test::HasFailure()) cv::imwrite(::testing::TempDir() + "face_attachment_gl.png", shot);
}

#endif

}  // namespace
}  // namespace avateer::avatar
