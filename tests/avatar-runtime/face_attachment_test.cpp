// The live face on an avatar (face_attachment.h). Built twice: without AVATEER_FACE_GL the CPU
// rules (placement and scale, the head's rotation, Algorithm 2's frontal property, texture
// pairing by sequence, the local face, errors), label unit; with it, the face rendered offscreen
// (EGL), label gl: on the capsule man, the texture's colour around the projected chin anchor;
// alone, a local face textured at its own coordinates (updated each frame), and the two-sided light.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <limits>

#include "avateer/avatar_runtime/face_attachment.h"
#include "avateer/avatar_runtime/scene.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/render/camera.h"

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

// The local case: a face already rebuilt, with the frame it came from.
struct LocalFace {
  face::ReconstructedFace rebuilt;
  cv::Mat frame;
};

LocalFace local_face(const cv::Scalar& bgr = {10, 20, 30}) {
  const schema::FaceFrame f = frontal_face(3, 12);
  return {face::reconstruct_face(f.landmarks, f.image_width, f.image_height, *default_template()).value(), cv::Mat(480, 640, CV_8UC3, bgr)};
}

TEST(FaceAttachment, ALocalFaceComesWithItsOwnFrameAsTheTexture) {
  const face::FaceTemplate& t = *default_template();
  LocalFace local = local_face();
  FaceAttachment face = FaceAttachment::create(default_template()).value();
  ASSERT_TRUE(face.set_face(frontal_face(5)));
  ASSERT_TRUE(face.set_texture(solid_texture(7, {200, 0, 0})));  // waits for frame 7
  ASSERT_TRUE(face.set_local_face(local.rebuilt, local.frame));
  ASSERT_TRUE(face.visible());
  EXPECT_EQ(face.reconstructed()->vertices, local.rebuilt.vertices);
  // Algorithm 2's coordinates in render's convention, (u, 1 - v), at once: no pairing to wait for.
  const render::VertexUvs& uv = face.texcoords();
  ASSERT_EQ(uv.rows(), t.vertex_count());
  for (Eigen::Index i = 0; i < uv.rows(); ++i) {
    ASSERT_EQ(uv(i, 0), static_cast<float>(local.rebuilt.texcoords(i, 0))) << i;
    ASSERT_EQ(uv(i, 1), static_cast<float>(1.0 - local.rebuilt.texcoords(i, 1))) << i;
  }
  EXPECT_EQ(cv::norm(face.texture_image(), local.frame, cv::NORM_INF), 0);
  local.frame.setTo(cv::Scalar(0, 0, 0));  // the attachment keeps its own copy
  EXPECT_EQ(face.texture_image().at<cv::Vec3b>(5, 5), cv::Vec3b(10, 20, 30));
  // The texture that waited for frame 7 was dropped: frame 7 leaves the local frame in use.
  ASSERT_TRUE(face.set_face(frontal_face(7)));
  EXPECT_EQ(face.texture_image().at<cv::Vec3b>(5, 5), cv::Vec3b(10, 20, 30));
  // hide() hides it until the next face.
  face.hide();
  EXPECT_FALSE(face.visible());
  EXPECT_EQ(face.placed_vertices({}).rows(), 0);
  ASSERT_TRUE(face.set_local_face(local.rebuilt, local.frame));
  EXPECT_TRUE(face.visible());
  EXPECT_EQ(face.placed_vertices({}).rows(), t.vertex_count());  // the identity placement: template space
}

TEST(FaceAttachment, RefusesALocalFaceItCannotUseNamingTheFieldAndChangesNothing) {
  const LocalFace good = local_face();
  FaceAttachment face = FaceAttachment::create(default_template()).value();
  ASSERT_TRUE(face.set_local_face(good.rebuilt, good.frame));
  const render::VertexUvs before = face.texcoords();
  auto expect_refused = [&](const face::ReconstructedFace& f, const cv::Mat& image, const std::string& field) {
    const Status s = face.set_local_face(f, image);
    ASSERT_FALSE(s) << field;
    EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(s.error().source(), "FaceAttachment::set_local_face");
    EXPECT_EQ(s.error().field(), field) << s.error().message();
  };
  face::ReconstructedFace bad = good.rebuilt;
  bad.vertices.conservativeResize(10, 3);
  expect_refused(bad, good.frame, "face.vertices");
  bad = good.rebuilt;
  bad.texcoords(3, 0) = std::numeric_limits<double>::infinity();
  expect_refused(bad, good.frame, "face.texcoords[3]");
  expect_refused(good.rebuilt, cv::Mat(), "image");
  expect_refused(good.rebuilt, cv::Mat(480, 640, CV_8UC1, cv::Scalar(7)), "image");
  EXPECT_TRUE(face.visible());
  EXPECT_EQ(face.texcoords(), before);
  EXPECT_EQ(face.texture_image().at<cv::Vec3b>(5, 5), cv::Vec3b(10, 20, 30));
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

// A camera in front of the template's neutral (its bounding-box centre on the axis), the model
// turned by `yaw` radians about +Y first: the local face drawn with the identity placement.
struct FrontCamera {
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity(), view, projection;

  Eigen::Vector2i pixel(const Eigen::Vector3d& v, int width, int height) const {
    const Eigen::Vector4f c = projection * view * model * v.cast<float>().homogeneous();
    const Eigen::Vector2f ndc = c.head<2>() / c.w();
    return {static_cast<int>((ndc.x() + 1) / 2 * width), static_cast<int>((1 - ndc.y()) / 2 * height)};
  }
};

FrontCamera front_camera(float yaw, int width, int height) {
  const Eigen::MatrixX3d& n = default_template()->neutral;
  const Eigen::Vector3f centre = ((n.colwise().minCoeff() + n.colwise().maxCoeff()) / 2).transpose().cast<float>();
  FrontCamera c;
  c.model.topLeftCorner<3, 3>() = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitY()).toRotationMatrix();
  c.model = c.model * Eigen::Affine3f(Eigen::Translation3f(-centre)).matrix();
  c.view = render::look_at({0, 0, 0.6f}, {0, 0, 0}, {0, 1, 0});
  c.projection = render::perspective(0.5f, static_cast<float>(width) / height, 0.05f, 5.0f);
  return c;
}

TEST_F(FaceGl, ALocalFaceIsTexturedAtItsOwnCoordinatesNewOnesEachFrame) {
  const face::FaceTemplate& t = *default_template();
  const schema::FaceFrame f = frontal_face(0);
  face::ReconstructedFace rebuilt = face::reconstruct_face(f.landmarks, f.image_width, f.image_height, t).value();
  // The frame in four colours, split at the nose tip's pixel.
  const Eigen::Vector2d nose = f.landmarks.row(t.manifest.ibug68[30]).transpose();
  cv::Mat frame(f.image_height, f.image_width, CV_8UC3);
  const cv::Vec3b red(0, 0, 255), green(0, 255, 0), blue(255, 0, 0), yellow(0, 255, 255);
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) frame.at<cv::Vec3b>(y, x) = y < nose.y() ? (x < nose.x() ? red : green) : (x < nose.x() ? blue : yellow);
  }
  FaceAttachment face = FaceAttachment::create(default_template(), {.lit = false}).value();
  const FrontCamera cam = front_camera(0, kWidth, kHeight);
  // Where the rebuilt face has a landmark, or the midpoint of two (the lower cheeks, between the
  // jaw and the mouth's corners, lie inside the surface, unlike the jaw line itself).
  const std::vector<int>& ib = t.manifest.ibug68;
  auto at = [&](int a, int b) { return Eigen::Vector3d((rebuilt.vertices.row(ib[a]) + rebuilt.vertices.row(ib[b])) / 2); };
  const Eigen::Vector3d right_brow = at(19, 19), left_brow = at(24, 24), right_cheek = at(4, 48), left_cheek = at(12, 54);
  auto colour_at = [&](const Eigen::Vector3d& v) {
    EXPECT_TRUE(device_->clear());
    const Status drawn = face.draw(*device_, {}, cam.model, cam.view, cam.projection);
    EXPECT_TRUE(drawn) << drawn.error().message();
    const cv::Mat shot = device_->read_pixels(render::PixelFormat::kBgr).value();
    const Eigen::Vector2i p = cam.pixel(v, kWidth, kHeight);
    return shot.at<cv::Vec3b>(p.y(), p.x());
  };
  // Frontal, the face's right (iBUG 19, 4) is on the viewer's left in the frame and the render.
  ASSERT_TRUE(face.set_local_face(rebuilt, frame));
  EXPECT_EQ(colour_at(right_brow), red);
  EXPECT_EQ(colour_at(left_brow), green);
  EXPECT_EQ(colour_at(right_cheek), blue);
  EXPECT_EQ(colour_at(left_cheek), yellow);
  // The next frame's coordinates mirrored (u -> 1 - u): the same mesh now samples the other side.
  rebuilt.texcoords.col(0) = (1.0 - rebuilt.texcoords.col(0).array()).matrix();
  ASSERT_TRUE(face.set_local_face(rebuilt, frame));
  EXPECT_EQ(colour_at(right_brow), green);
  EXPECT_EQ(colour_at(left_brow), red);
  EXPECT_EQ(colour_at(right_cheek), yellow);
  EXPECT_EQ(colour_at(left_cheek), blue);
}

TEST_F(FaceGl, TwoSidedLightLightsTheBackOfTheFaceOneSidedLeavesTheAmbient) {
  const schema::FaceFrame f = frontal_face(0);
  const face::ReconstructedFace rebuilt = face::reconstruct_face(f.landmarks, f.image_width, f.image_height, *default_template()).value();
  const cv::Mat white(f.image_height, f.image_width, CV_8UC3, cv::Scalar(255, 255, 255));
  const FrontCamera behind = front_camera(static_cast<float>(M_PI), kWidth, kHeight);
  auto mean_face_gray = [&](bool two_sided, int* ambient_pixels) {
    FaceAttachment face = FaceAttachment::create(default_template(), {.two_sided = two_sided}).value();
    EXPECT_TRUE(face.set_local_face(rebuilt, white));
    EXPECT_TRUE(device_->clear({.color = Eigen::Vector4f(0, 0, 0, 1)}));
    EXPECT_TRUE(face.draw(*device_, {}, behind.model, behind.view, behind.projection));
    const cv::Mat shot = device_->read_pixels(render::PixelFormat::kBgr).value();
    double sum = 0;
    int n = 0;
    *ambient_pixels = 0;
    for (int y = 0; y < shot.rows; ++y) {
      for (int x = 0; x < shot.cols; ++x) {
        const int g = shot.at<cv::Vec3b>(y, x)[1];
        if (g == 0) continue;  // the black background
        sum += g;
        ++n;
        *ambient_pixels += std::abs(g - static_cast<int>(std::lround(255 * render::kLambertAmbient))) <= 1;
      }
    }
    EXPECT_GT(n, kWidth * kHeight / 10) << "the face covers a good part of the picture";
    return n ? sum / n : 0.0;
  };
  int ambient_two = 0, ambient_one = 0;
  const double two = mean_face_gray(true, &ambient_two);
  const double one = mean_face_gray(false, &ambient_one);
  EXPECT_GT(two, one + 60) << "two-sided " << two << ", one-sided " << one;
  EXPECT_LT(ambient_two, ambient_one / 10);
  EXPECT_GT(one, 255 * render::kLambertAmbient - 1);  // never below the ambient term
}

#endif

}  // namespace
}  // namespace avateer::avatar
