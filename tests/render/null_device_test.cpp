// The Device front end through the null backend: handle lifetimes and generations, refusal of
// stale handles, the checks each call makes, sizes, the call log, and save_png. No GPU needed.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "avateer/render/device.h"
#include "render_test_support.h"
#include "testing.h"

namespace avateer::render {
namespace {

using render::testing::rect;
using render::testing::rgba8;

Device null_device(int width = 64, int height = 48) {
  auto d = Device::create({.backend = Backend::kNull, .width = width, .height = height});
  EXPECT_TRUE(d) << d.error().message();
  return std::move(d.value());
}

MeshData points(int n) {
  MeshData m;
  m.positions = VertexPositions::Zero(n, 3);
  m.primitive = Primitive::kPoints;
  return m;
}

TEST(NullDevice, CreatesWithTheRequestedSize) {
  Device d = null_device(64, 48);
  EXPECT_EQ(d.backend(), Backend::kNull);
  EXPECT_EQ(d.description(), "null");
  EXPECT_EQ(d.framebuffer_size(), (Size{64, 48}));
  EXPECT_EQ(d.native_window(), nullptr);
  const DeviceStats s = d.stats();
  EXPECT_EQ(s.meshes, 0u);
  EXPECT_EQ(s.programs, 5u);                // the built-ins
  EXPECT_TRUE(d.recorded_calls().empty());  // making the built-ins is not logged
}

TEST(NullDevice, BadSizesAreRefused) {
  for (Size bad : {Size{0, 10}, Size{10, -1}, Size{kMaxFramebufferSide + 1, 10}}) {
    auto d = Device::create({.backend = Backend::kNull, .width = bad.width, .height = bad.height});
    ASSERT_FALSE(d) << bad.width << " x " << bad.height;
    EXPECT_EQ(d.error().kind(), ErrorKind::kInvalid);
    EXPECT_EQ(d.error().field(), "width, height");
  }
  Device d = null_device();
  EXPECT_FALSE(d.resize(0, 5));
  EXPECT_EQ(d.framebuffer_size(), (Size{64, 48}));
}

TEST(NullDevice, HandlesCarryGenerationsAndSlotsAreReused) {
  Device d = null_device();
  const MeshHandle a = d.create_mesh(rect(-1, -1, 1, 1)).value();
  const MeshHandle b = d.create_mesh(points(5)).value();
  EXPECT_EQ(a, (MeshHandle{1, 1}));
  EXPECT_EQ(b, (MeshHandle{2, 1}));
  EXPECT_TRUE(d.alive(a));
  ASSERT_TRUE(d.destroy(a));
  EXPECT_FALSE(d.alive(a));
  EXPECT_TRUE(d.alive(b));
  EXPECT_EQ(d.stats().meshes, 1u);
  // The freed slot comes back with the next generation; the old handle stays dead.
  const MeshHandle c = d.create_mesh(points(2)).value();
  EXPECT_EQ(c, (MeshHandle{1, 2}));
  EXPECT_TRUE(d.alive(c));
  EXPECT_FALSE(d.alive(a));
  EXPECT_EQ(d.mesh_info(c).value().vertices, 2);
}

TEST(NullDevice, AStaleHandleIsAnErrorNotACrash) {
  Device d = null_device();
  const ProgramHandle unlit = d.builtin_program(BuiltinProgram::kUnlitColor);
  const MeshHandle m = d.create_mesh(rect(-1, -1, 1, 1)).value();
  ASSERT_TRUE(d.destroy(m));
  const MeshHandle reused = d.create_mesh(rect(-1, -1, 1, 1)).value();  // same slot, generation 2

  const Status drawn = d.draw(m, unlit, {});
  ASSERT_FALSE(drawn);
  EXPECT_EQ(drawn.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(drawn.error().source(), "render::Device::draw");
  EXPECT_EQ(drawn.error().field(), "mesh");
  EXPECT_NE(drawn.error().what().find("stale"), std::string::npos) << drawn.error().message();
  EXPECT_NE(drawn.error().what().find("generation 2"), std::string::npos) << drawn.error().message();

  EXPECT_FALSE(d.destroy(m));  // destroying twice is refused too...
  EXPECT_FALSE(d.update_positions(m, VertexPositions::Zero(4, 3)));
  EXPECT_FALSE(d.mesh_info(m));
  EXPECT_TRUE(d.alive(reused));  // ...and does not touch the slot's new tenant
  EXPECT_TRUE(d.draw(reused, unlit, {}));
  EXPECT_EQ(d.stats().draws, 1u);
}

TEST(NullDevice, EmptyAndForeignHandlesAreRefused) {
  Device d = null_device();
  const ProgramHandle unlit = d.builtin_program(BuiltinProgram::kUnlitColor);
  const Status empty = d.draw(MeshHandle{}, unlit, {});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().what().find("empty"), std::string::npos) << empty.error().message();
  const Status foreign = d.draw(MeshHandle{7, 1}, unlit, {});
  ASSERT_FALSE(foreign);
  EXPECT_NE(foreign.error().what().find("names no slot"), std::string::npos) << foreign.error().message();
}

TEST(NullDevice, TexturesHaveLifetimesAndSizes) {
  Device d = null_device();
  const TextureHandle t = d.create_texture(cv::Mat(6, 10, CV_8UC3, cv::Scalar(1, 2, 3))).value();
  EXPECT_EQ(t, (TextureHandle{1, 1}));
  TextureInfo info = d.texture_info(t).value();
  EXPECT_EQ(info.width, 10);
  EXPECT_EQ(info.height, 6);
  EXPECT_EQ(info.channels, 3);
  ASSERT_TRUE(d.update_texture(t, cv::Mat(4, 3, CV_8UC1, cv::Scalar(9))));  // a new size and format
  info = d.texture_info(t).value();
  EXPECT_EQ(info.width, 3);
  EXPECT_EQ(info.height, 4);
  EXPECT_EQ(info.channels, 1);
  ASSERT_TRUE(d.destroy(t));
  EXPECT_FALSE(d.alive(t));
  EXPECT_FALSE(d.update_texture(t, cv::Mat(4, 3, CV_8UC1)));
  EXPECT_FALSE(d.texture_info(t));
  // A draw naming the stale texture is refused, even with a program that ignores textures.
  const MeshHandle m = d.create_mesh(rect(-1, -1, 1, 1)).value();
  const Status s = d.draw(m, d.builtin_program(BuiltinProgram::kUnlitColor), {.texture = t});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "params.texture");
}

TEST(NullDevice, UnsupportedImagesAreRefused) {
  Device d = null_device();
  auto floats = d.create_texture(cv::Mat(4, 4, CV_32FC3));
  ASSERT_FALSE(floats);
  EXPECT_EQ(floats.error().kind(), ErrorKind::kUnsupported);
  EXPECT_NE(floats.error().what().find("CV_32FC3"), std::string::npos) << floats.error().message();
  auto empty = d.create_texture(cv::Mat());
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().kind(), ErrorKind::kInvalid);
  auto huge = d.create_texture(cv::Mat(1, 16385, CV_8UC1));
  ASSERT_FALSE(huge);
  EXPECT_NE(huge.error().what().find("16384"), std::string::npos) << huge.error().message();
  EXPECT_EQ(d.stats().textures, 0u);  // nothing half-made
}

TEST(NullDevice, BuiltinProgramsCannotBeDestroyed) {
  Device d = null_device();
  const ProgramHandle lambert = d.builtin_program(BuiltinProgram::kLambert);
  EXPECT_TRUE(d.alive(lambert));
  const Status s = d.destroy(lambert);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().what().find("built-in"), std::string::npos) << s.error().message();
  EXPECT_TRUE(d.alive(lambert));
}

TEST(NullDevice, CustomProgramsLiveUntilDestroyed) {
  Device d = null_device();
  ProgramSource src = builtin_program_source(BuiltinProgram::kUnlitColor);
  src.name = "mine";
  const ProgramHandle p = d.create_program(src).value();
  EXPECT_EQ(d.stats().programs, 6u);
  ASSERT_TRUE(d.destroy(p));
  EXPECT_FALSE(d.alive(p));
  const MeshHandle m = d.create_mesh(rect(-1, -1, 1, 1)).value();
  const Status s = d.draw(m, p, {});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field(), "program");
  auto empty = d.create_program({"blank", "", "void main() {}"});
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().field(), "vertex shader");
  EXPECT_NE(empty.error().source().find("blank"), std::string::npos);
}

TEST(NullDevice, DrawRefusesAMeshLackingWhatTheProgramReads) {
  Device d = null_device();
  MeshData bare = rect(-1, -1, 1, 1);
  bare.normals.resize(0, 3);
  bare.uvs.resize(0, 2);
  const MeshHandle m = d.create_mesh(bare).value();
  const TextureHandle t = d.create_texture(cv::Mat(2, 2, CV_8UC4, cv::Scalar::all(255))).value();

  const Status lit = d.draw(m, d.builtin_program(BuiltinProgram::kLambert), {});
  ASSERT_FALSE(lit);
  EXPECT_EQ(lit.error().field(), "mesh.normals");
  EXPECT_NE(lit.error().what().find("lambert"), std::string::npos) << lit.error().message();

  const Status textured = d.draw(m, d.builtin_program(BuiltinProgram::kTextured), {.texture = t});
  ASSERT_FALSE(textured);
  EXPECT_EQ(textured.error().field(), "mesh.uvs");

  const MeshHandle full = d.create_mesh(rect(-1, -1, 1, 1)).value();
  const Status no_texture = d.draw(full, d.builtin_program(BuiltinProgram::kTextured), {});
  ASSERT_FALSE(no_texture);
  EXPECT_EQ(no_texture.error().field(), "params.texture");
  EXPECT_TRUE(d.draw(full, d.builtin_program(BuiltinProgram::kTextured), {.texture = t}));
  EXPECT_TRUE(d.draw(full, d.builtin_program(BuiltinProgram::kLambert), {}));
  EXPECT_EQ(d.stats().draws, 2u);
}

TEST(NullDevice, DrawParametersAndViewportsAreChecked) {
  Device d = null_device(64, 48);
  const MeshHandle m = d.create_mesh(points(3)).value();
  const ProgramHandle unlit = d.builtin_program(BuiltinProgram::kUnlitColor);
  EXPECT_FALSE(d.draw(m, unlit, {.point_size = 0.5f}));
  EXPECT_FALSE(d.draw(m, unlit, {.point_size = 65.0f}));
  EXPECT_TRUE(d.draw(m, unlit, {.point_size = 64.0f}));
  DrawParams nan;
  nan.mvp(0, 0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(d.draw(m, unlit, nan));

  d.set_viewport({40, 10, 30, 10});  // runs past the right edge
  const Status outside = d.draw(m, unlit, {});
  ASSERT_FALSE(outside);
  EXPECT_EQ(outside.error().field(), "viewport");
  EXPECT_NE(outside.error().what().find("64 x 48"), std::string::npos) << outside.error().message();
  d.set_viewport({32, 24, 32, 24});  // the bottom-right quadrant: fits exactly
  EXPECT_TRUE(d.draw(m, unlit, {}));
  EXPECT_EQ(d.recorded_calls().back().viewport, (Viewport{32, 24, 32, 24}));
  d.set_viewport({});  // the whole framebuffer, whatever its size
  ASSERT_TRUE(d.resize(20, 10));
  EXPECT_TRUE(d.draw(m, unlit, {}));
  EXPECT_EQ(d.recorded_calls().back().viewport, (Viewport{0, 0, 20, 10}));
}

TEST(NullDevice, UpdatesKeepTheVertexCountAndTheAttributes) {
  Device d = null_device();
  MeshData quad = rect(-1, -1, 1, 1);
  quad.colors = VertexColors::Ones(4, 4);
  quad.normals.resize(0, 3);
  const MeshHandle m = d.create_mesh(quad).value();
  EXPECT_TRUE(d.update_positions(m, VertexPositions::Ones(4, 3)));
  EXPECT_TRUE(d.update_colors(m, VertexColors::Zero(4, 4)));
  const Status wrong_count = d.update_positions(m, VertexPositions::Ones(5, 3));
  ASSERT_FALSE(wrong_count);
  EXPECT_NE(wrong_count.error().what().find("expected 4 rows"), std::string::npos) << wrong_count.error().message();
  const Status absent = d.update_normals(m, VertexNormals::Ones(4, 3));
  ASSERT_FALSE(absent);
  EXPECT_EQ(absent.error().field(), "normals");
  VertexPositions nan = VertexPositions::Ones(4, 3);
  nan(3, 0) = std::numeric_limits<float>::infinity();
  const Status non_finite = d.update_positions(m, nan);
  ASSERT_FALSE(non_finite);
  EXPECT_EQ(non_finite.error().field(), "positions[3]");
  const MeshInfo info = d.mesh_info(m).value();
  EXPECT_EQ(info.vertices, 4);
  EXPECT_EQ(info.indices, 6);
  EXPECT_TRUE(info.has_colors);
  EXPECT_FALSE(info.has_normals);
}

TEST(NullDevice, UvsUpdateInPlaceOnMeshesMadeWithThem) {
  Device d = null_device();
  const MeshHandle with = d.create_mesh(rect(-1, -1, 1, 1)).value();  // rect() has uvs
  d.clear_recorded_calls();
  VertexUvs uvs(4, 2);
  uvs << 0.25f, 0.75f, 0.75f, 0.75f, 0.75f, 0.25f, 0.25f, 0.25f;
  ASSERT_TRUE(d.update_uvs(with, uvs));
  ASSERT_EQ(d.recorded_calls().size(), 1u);
  EXPECT_EQ(d.recorded_calls()[0].kind, CallKind::kUpdateMesh);
  EXPECT_EQ(d.recorded_calls()[0].id, with.id);
  EXPECT_EQ(d.recorded_calls()[0].count, 4);
  EXPECT_TRUE(d.mesh_info(with).value().has_uvs);

  const Status wrong_count = d.update_uvs(with, VertexUvs::Zero(3, 2));
  ASSERT_FALSE(wrong_count);
  EXPECT_EQ(wrong_count.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(wrong_count.error().field(), "uvs");
  EXPECT_NE(wrong_count.error().what().find("expected 4 rows (N x 2"), std::string::npos) << wrong_count.error().message();
  VertexUvs nan = uvs;
  nan(2, 1) = std::numeric_limits<float>::quiet_NaN();
  const Status non_finite = d.update_uvs(with, nan);
  ASSERT_FALSE(non_finite);
  EXPECT_EQ(non_finite.error().field(), "uvs[2]");
  EXPECT_EQ(non_finite.error().source(), "render::Device::update_uvs");

  MeshData bare = rect(-1, -1, 1, 1);
  bare.uvs.resize(0, 2);
  const MeshHandle without = d.create_mesh(bare).value();
  const Status absent = d.update_uvs(without, uvs);
  ASSERT_FALSE(absent);
  EXPECT_EQ(absent.error().field(), "uvs");
  EXPECT_FALSE(d.mesh_info(without).value().has_uvs);  // an attribute cannot be added

  ASSERT_TRUE(d.destroy(with));
  const Status stale = d.update_uvs(with, uvs);
  ASSERT_FALSE(stale);
  EXPECT_EQ(stale.error().field(), "mesh");
  EXPECT_EQ(d.recorded_calls().size(), 3u);  // the good update, the second create and the destroy only
}

TEST(NullDevice, ReadbackIsTheLastClearColour) {
  Device d = null_device(8, 5);
  cv::Mat before = d.read_pixels().value();
  EXPECT_EQ(cv::countNonZero(before.reshape(1)), 0);  // nothing cleared yet
  ASSERT_TRUE(d.clear({.color = rgba8(10, 20, 30, 40)}));
  const MeshHandle m = d.create_mesh(rect(-1, -1, 1, 1)).value();
  ASSERT_TRUE(d.draw(m, d.builtin_program(BuiltinProgram::kUnlitColor), {.color = rgba8(255, 0, 0)}));  // draws nothing
  const cv::Mat bgra = d.read_pixels(PixelFormat::kBgra).value();
  ASSERT_EQ(bgra.type(), CV_8UC4);
  EXPECT_EQ(bgra.cols, 8);
  EXPECT_EQ(bgra.rows, 5);
  EXPECT_EQ(cv::norm(bgra, cv::Mat(5, 8, CV_8UC4, cv::Scalar(30, 20, 10, 40)), cv::NORM_INF), 0.0);
  const cv::Mat bgr = d.read_pixels(PixelFormat::kBgr).value();
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(4, 7), cv::Vec3b(30, 20, 10));
  ASSERT_TRUE(d.clear({.clear_color = false}));  // depth only: the colour stays
  EXPECT_EQ(d.read_pixels(PixelFormat::kBgr).value().at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
}

TEST(NullDevice, RecordsEveryCallWithItsSizes) {
  Device d = null_device(64, 48);
  const MeshHandle m = d.create_mesh(rect(-1, -1, 1, 1)).value();
  const TextureHandle t = d.create_texture(cv::Mat(3, 5, CV_8UC4, cv::Scalar::all(0))).value();
  const ProgramHandle textured = d.builtin_program(BuiltinProgram::kTextured);
  ASSERT_TRUE(d.clear({.color = rgba8(1, 2, 3)}));
  DrawParams params;
  params.texture = t;
  params.mvp(0, 3) = 0.25f;
  ASSERT_TRUE(d.draw(m, textured, params));
  ASSERT_TRUE(d.draw(m, textured, {.texture = t, .fill = FillMode::kPoints, .point_size = 4}));
  ASSERT_TRUE(d.read_pixels());
  ASSERT_TRUE(d.swap_buffers());
  ASSERT_TRUE(d.destroy(m));

  const std::vector<RecordedCall>& calls = d.recorded_calls();
  std::vector<CallKind> kinds;
  for (const RecordedCall& c : calls) kinds.push_back(c.kind);
  EXPECT_EQ(kinds, (std::vector<CallKind>{CallKind::kCreateMesh, CallKind::kCreateTexture, CallKind::kClear, CallKind::kDraw, CallKind::kDraw,
                                          CallKind::kReadPixels, CallKind::kSwapBuffers, CallKind::kDestroyMesh}));
  EXPECT_EQ(calls[0].count, 4);  // vertices
  EXPECT_EQ(calls[1].size, (Size{5, 3}));
  EXPECT_EQ(calls[1].count, 4);  // channels
  EXPECT_EQ(calls[2].clear.color, rgba8(1, 2, 3));
  EXPECT_EQ(calls[3].id, m.id);
  EXPECT_EQ(calls[3].program, textured);
  EXPECT_EQ(calls[3].count, 6);  // indices
  EXPECT_EQ(calls[3].draw.mvp(0, 3), 0.25f);
  EXPECT_EQ(calls[3].draw.texture, t);
  EXPECT_EQ(calls[3].size, (Size{64, 48}));
  EXPECT_EQ(calls[4].count, 4);  // points: every vertex once
  EXPECT_EQ(calls[5].size, (Size{64, 48}));
  const DeviceStats s = d.stats();
  EXPECT_EQ(s.clears, 1u);
  EXPECT_EQ(s.draws, 2u);
  EXPECT_EQ(s.elements_drawn, 10u);
  EXPECT_EQ(s.frames, 1u);
  d.clear_recorded_calls();
  EXPECT_TRUE(d.recorded_calls().empty());
  // A refused call is not recorded.
  EXPECT_FALSE(d.draw(m, textured, {.texture = t}));
  EXPECT_TRUE(d.recorded_calls().empty());
}

TEST(NullDevice, TheFrameLoopApiIsInertButConsistent) {
  Device d = null_device();
  EXPECT_FALSE(d.should_close());
  d.poll_events();
  d.wait_events(0.001);
  d.set_should_close(true);
  EXPECT_TRUE(d.should_close());
  EXPECT_TRUE(d.make_current());
  for (Key k : {Key::kEscape, Key::kEnter, Key::kSpace, Key::kA, Key::kQ, Key::kZ}) EXPECT_FALSE(d.key_pressed(k));  // no keyboard
}

TEST(NullDevice, SavePngWritesTheClearedImage) {
  avateer::testing::ScratchDir dir;
  Device d = null_device(7, 3);
  ASSERT_TRUE(d.clear({.color = rgba8(200, 100, 50, 255)}));
  ASSERT_TRUE(d.save_png(dir / "frame.png"));
  const cv::Mat back = cv::imread((dir / "frame.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(back.empty());
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(back.size(), cv::Size(7, 3));
  EXPECT_EQ(back.at<cv::Vec3b>(2, 6), cv::Vec3b(50, 100, 200));
  const Status missing = d.save_png(dir / "no" / "such" / "folder" / "frame.png");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  EXPECT_NE(missing.error().message().find("frame.png"), std::string::npos) << missing.error().message();
}

TEST(NullDevice, AMovedDeviceKeepsItsResources) {
  Device a = null_device();
  const MeshHandle m = a.create_mesh(rect(-1, -1, 1, 1)).value();
  Device b = std::move(a);
  EXPECT_TRUE(b.alive(m));
  a = std::move(b);  // a moved-from Device may be assigned to
  EXPECT_TRUE(a.alive(m));
}

}  // namespace
}  // namespace avateer::render
