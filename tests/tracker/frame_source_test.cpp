// FrameSource without real data (label: unit): image folders and recordings made here from
// generated images, the camera's error paths (this machine has no camera), the spec checks.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "avateer/tracker/frame_source.h"
#include "testing.h"

namespace avateer::tracker {
namespace {

using Kind = SourceSpec::Kind;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A w x h BGR image of one colour.
cv::Mat solid(int w, int h, cv::Scalar bgr) { return cv::Mat(h, w, CV_8UC3, bgr); }

void write_image(const std::filesystem::path& path, const cv::Mat& image) { ASSERT_TRUE(cv::imwrite(path.string(), image)) << path; }

void write_bytes(const std::filesystem::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::vector<std::uint8_t> jpeg_of(const cv::Mat& image) {
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".jpg", image, out));
  return out;
}

// Every frame until the end; fails the test on an error.
std::vector<Frame> read_all(FrameSource& src) {
  std::vector<Frame> frames;
  while (true) {
    Result<std::optional<Frame>> f = src.next();
    EXPECT_TRUE(f) << f.error().message();
    if (!f || !f->has_value()) break;
    frames.push_back(std::move(**f));
  }
  return frames;
}

SourceSpec images_spec(const std::filesystem::path& folder, double fps = 0) {
  SourceSpec spec;
  spec.kind = Kind::kImages;
  spec.path = folder;
  spec.fps = fps;
  return spec;
}

SourceSpec replay_spec(const std::filesystem::path& file, const std::string& user = "") {
  SourceSpec spec;
  spec.kind = Kind::kReplay;
  spec.path = file;
  spec.user = user;
  return spec;
}

// ---- image folders -----------------------------------------------------------------------------

TEST(FrameSourceImages, SortedByNameTimedByPeriodSkippingOtherFiles) {
  testing::ScratchDir dir;
  write_image(dir / "b.png", solid(40, 30, {0, 255, 0}));
  write_image(dir / "a.jpg", solid(32, 24, {255, 0, 0}));
  write_image(dir / "c.BMP", solid(16, 16, {0, 0, 255}));
  write_bytes(dir / "notes.txt", "not an image");
  write_bytes(dir / "README", "no extension");
  std::filesystem::create_directory(dir / "sub.png");  // a folder with an image's name
  write_image(dir / "sub.png" / "inner.png", solid(8, 8, {9, 9, 9}));

  Result<FrameSource> src = FrameSource::open(images_spec(dir.path()));
  ASSERT_TRUE(src) << src.error().message();
  EXPECT_EQ(src->info().kind, Kind::kImages);
  EXPECT_FALSE(src->info().live);
  EXPECT_EQ(src->info().frame_count, 3);
  EXPECT_DOUBLE_EQ(src->info().fps, kDefaultImageFolderFps);
  EXPECT_EQ(src->info().width, 0);  // the images differ in size
  EXPECT_TRUE(contains(src->info().name, dir.path().string())) << src->info().name;

  const std::vector<Frame> frames = read_all(*src);
  ASSERT_EQ(frames.size(), 3u);
  const int widths[] = {32, 40, 16}, heights[] = {24, 30, 16};
  const cv::Vec3b colours[] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(frames[i].index, i);
    EXPECT_EQ(frames[i].capture_time_ns, i * 40'000'000LL);
    EXPECT_EQ(frames[i].image.type(), CV_8UC3);
    EXPECT_EQ(frames[i].image.cols, widths[i]);
    EXPECT_EQ(frames[i].image.rows, heights[i]);
    const cv::Vec3b px = frames[i].image.at<cv::Vec3b>(frames[i].image.rows / 2, frames[i].image.cols / 2);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], colours[i][c], 8) << "channel " << c;  // a.jpg is lossy
  }
  // The end stays the end.
  for (int k = 0; k < 2; ++k) {
    Result<std::optional<Frame>> f = src->next();
    ASSERT_TRUE(f);
    EXPECT_FALSE(f->has_value());
  }
  EXPECT_EQ(src->frames_read(), 3);
}

TEST(FrameSourceImages, FpsOptionSetsThePeriod) {
  testing::ScratchDir dir;
  for (int i = 0; i < 3; ++i) write_image(dir / ("f" + std::to_string(i) + ".png"), solid(4, 4, {1, 2, 3}));
  Result<FrameSource> src = FrameSource::open(images_spec(dir.path(), 10));
  ASSERT_TRUE(src) << src.error().message();
  EXPECT_DOUBLE_EQ(src->info().fps, 10);
  const std::vector<Frame> frames = read_all(*src);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[2].capture_time_ns, 200'000'000);
}

TEST(FrameSourceImages, GreyAlphaAnd16BitImagesComeOutAs8BitBgr) {
  testing::ScratchDir dir;
  write_image(dir / "1_grey.png", cv::Mat(10, 12, CV_8UC1, cv::Scalar(77)));
  write_image(dir / "2_bgra.png", cv::Mat(10, 12, CV_8UC4, cv::Scalar(10, 20, 30, 128)));
  write_image(dir / "3_deep.png", cv::Mat(10, 12, CV_16UC3, cv::Scalar(256 * 50, 256 * 60, 256 * 70)));
  write_image(dir / "4_grey.pgm", cv::Mat(5, 6, CV_8UC1, cv::Scalar(200)));
  Result<FrameSource> src = FrameSource::open(images_spec(dir.path()));
  ASSERT_TRUE(src) << src.error().message();
  const std::vector<Frame> frames = read_all(*src);
  ASSERT_EQ(frames.size(), 4u);
  for (const Frame& f : frames) EXPECT_EQ(f.image.type(), CV_8UC3) << "frame " << f.index;
  EXPECT_EQ(frames[0].image.at<cv::Vec3b>(3, 4), cv::Vec3b(77, 77, 77));
  EXPECT_EQ(frames[1].image.at<cv::Vec3b>(3, 4), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(frames[2].image.at<cv::Vec3b>(3, 4), cv::Vec3b(50, 60, 70));
  EXPECT_EQ(frames[3].image.at<cv::Vec3b>(2, 2), cv::Vec3b(200, 200, 200));
  EXPECT_EQ(frames[3].image.cols, 6);
}

TEST(FrameSourceImages, AnEmptyFolderIsAnError) {
  testing::ScratchDir dir;
  Result<FrameSource> empty = FrameSource::open(images_spec(dir.path()));
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().kind(), ErrorKind::kIo);
  EXPECT_TRUE(contains(empty.error().message(), dir.path().string())) << empty.error().message();
  EXPECT_TRUE(contains(empty.error().message(), "no images")) << empty.error().message();

  write_bytes(dir / "notes.txt", "only text here");
  Result<FrameSource> no_images = FrameSource::open(images_spec(dir.path()));
  ASSERT_FALSE(no_images);
  EXPECT_TRUE(contains(no_images.error().message(), "1 other")) << no_images.error().message();
}

TEST(FrameSourceImages, AMissingFolderOrAFileIsAnError) {
  testing::ScratchDir dir;
  Result<FrameSource> missing = FrameSource::open(images_spec(dir / "nowhere"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  EXPECT_TRUE(contains(missing.error().message(), "nowhere")) << missing.error().message();

  write_image(dir / "one.png", solid(4, 4, {0, 0, 0}));
  Result<FrameSource> file = FrameSource::open(images_spec(dir / "one.png"));
  ASSERT_FALSE(file);
  EXPECT_TRUE(contains(file.error().message(), "not a folder")) << file.error().message();
}

TEST(FrameSourceImages, ACorruptImageEndsTheRunNamingTheFile) {
  testing::ScratchDir dir;
  write_image(dir / "frame_000.png", solid(8, 8, {1, 1, 1}));
  write_bytes(dir / "frame_001.png", "\x89PNG\r\n\x1a\n but then nothing a decoder wants");
  write_image(dir / "frame_002.png", solid(8, 8, {2, 2, 2}));
  Result<FrameSource> src = FrameSource::open(images_spec(dir.path()));
  ASSERT_TRUE(src) << src.error().message();
  Result<std::optional<Frame>> first = src->next();
  ASSERT_TRUE(first) << first.error().message();
  ASSERT_TRUE(first->has_value());
  Result<std::optional<Frame>> bad = src->next();
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().kind(), ErrorKind::kParse);
  EXPECT_TRUE(contains(bad.error().message(), "frame_001.png")) << bad.error().message();
  // The run is over: no frame after the error.
  Result<std::optional<Frame>> after = src->next();
  ASSERT_TRUE(after);
  EXPECT_FALSE(after->has_value());
}

TEST(FrameSourceImages, ExtensionsAreMatchedInAnyCase) {
  for (const char* yes : {"a.jpg", "a.JPEG", "a.Png", "a.bmp", "a.ppm", "a.PGM", "a.tif", "a.TIFF", "a.webp", "dir/x.JpG"}) {
    EXPECT_TRUE(is_frame_image_path(yes)) << yes;
  }
  for (const char* no : {"a.txt", "a", "jpg", "a.jpg.bak", "a.gif", ".png.x"}) EXPECT_FALSE(is_frame_image_path(no)) << no;
}

// ---- replays -----------------------------------------------------------------------------------

schema::FaceFrame face_message(const std::string& user) {
  schema::FaceFrame f;
  f.user = user;
  f.image_width = 64;
  f.image_height = 48;
  f.template_id = "avateer-default";
  f.landmarks.resize(3, 2);
  f.landmarks << 10, 10, 20, 20, 30, 15;
  return f;
}

std::vector<std::uint8_t> texture_message(const std::string& user, const std::vector<std::uint8_t>& jpeg) {
  schema::TextureFrame t;
  t.user = user;
  t.jpeg = jpeg;
  return schema::encode_texture_frame(t).value();
}

// alice's face at 0 ms, then textures: alice 40x30 red at 10 ms, `second` (bob) 20x20 green at
// 25 ms, alice 48x36 blue at 50 ms.
std::filesystem::path write_test_recording(const testing::ScratchDir& dir, const std::string& second = "bob") {
  const auto path = dir / "session.avrec";
  schema::RecordingHeader header;
  header.patterns = {"avateer.lab.*.*"};
  Result<schema::RecordingWriter> w = schema::RecordingWriter::create(path, header);
  EXPECT_TRUE(w) << w.error().message();
  EXPECT_TRUE(w->append("avateer.lab.alice.face", 0, schema::encode_face_frame(face_message("alice")).value()));
  EXPECT_TRUE(w->append("avateer.lab.alice.texture", 10'000'000, texture_message("alice", jpeg_of(solid(40, 30, {0, 0, 255})))));
  EXPECT_TRUE(w->append("avateer.lab." + second + ".texture", 25'000'000, texture_message(second, jpeg_of(solid(20, 20, {0, 255, 0})))));
  EXPECT_TRUE(w->append("avateer.lab.alice.texture", 50'000'000, texture_message("alice", jpeg_of(solid(48, 36, {255, 0, 0})))));
  Status done = w->finish();
  EXPECT_TRUE(done) << done.error().message();
  return path;
}

TEST(FrameSourceReplay, TexturesComeOutAsFramesAtTheirOffsets) {
  testing::ScratchDir dir;
  const auto path = write_test_recording(dir, "alice");
  Result<FrameSource> src = FrameSource::open(replay_spec(path));
  ASSERT_TRUE(src) << src.error().message();
  EXPECT_EQ(src->info().kind, Kind::kReplay);
  EXPECT_EQ(src->info().frame_count, 3);
  EXPECT_NEAR(src->info().fps, 2 / 0.040, 1e-9);  // 3 textures over 40 ms
  EXPECT_TRUE(contains(src->info().name, "session.avrec")) << src->info().name;
  const std::vector<Frame> frames = read_all(*src);
  ASSERT_EQ(frames.size(), 3u);
  const std::int64_t times[] = {10'000'000, 25'000'000, 50'000'000};
  const int widths[] = {40, 20, 48};
  const cv::Vec3b colours[] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(frames[i].index, i);
    EXPECT_EQ(frames[i].capture_time_ns, times[i]);
    EXPECT_EQ(frames[i].image.type(), CV_8UC3);
    EXPECT_EQ(frames[i].image.cols, widths[i]);
    const cv::Vec3b px = frames[i].image.at<cv::Vec3b>(frames[i].image.rows / 2, frames[i].image.cols / 2);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], colours[i][c], 8) << "channel " << c;
  }
}

TEST(FrameSourceReplay, SeveralUsersNeedAChoice) {
  testing::ScratchDir dir;
  Result<FrameSource> src = FrameSource::open(replay_spec(write_test_recording(dir)));
  ASSERT_FALSE(src);
  EXPECT_EQ(src.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(src.error().field(), "user");
  EXPECT_TRUE(contains(src.error().message(), "alice (2)")) << src.error().message();
  EXPECT_TRUE(contains(src.error().message(), "bob (1)")) << src.error().message();
}

TEST(FrameSourceReplay, OnlyTheGivenUser) {
  testing::ScratchDir dir;
  const auto path = write_test_recording(dir);
  Result<FrameSource> src = FrameSource::open(replay_spec(path, "alice"));
  ASSERT_TRUE(src) << src.error().message();
  EXPECT_TRUE(contains(src->info().name, "alice")) << src->info().name;
  const std::vector<Frame> frames = read_all(*src);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].capture_time_ns, 10'000'000);
  EXPECT_EQ(frames[1].index, 1);
  EXPECT_EQ(frames[1].capture_time_ns, 50'000'000);
  EXPECT_EQ(frames[1].image.cols, 48);

  Result<FrameSource> carol = FrameSource::open(replay_spec(path, "carol"));
  ASSERT_FALSE(carol);
  EXPECT_EQ(carol.error().kind(), ErrorKind::kInvalid);
  EXPECT_TRUE(contains(carol.error().message(), "carol")) << carol.error().message();
  EXPECT_TRUE(contains(carol.error().message(), "alice (2)")) << carol.error().message();
}

TEST(FrameSourceReplay, ARecordingWithoutTexturesIsAnError) {
  testing::ScratchDir dir;
  schema::Recording r;
  r.header.patterns = {"avateer.lab.*.*"};
  r.messages.push_back({"avateer.lab.alice.face", 0, schema::encode_face_frame(face_message("alice")).value()});
  r.messages.push_back({"avateer.lab.alice.face", 5, schema::encode_face_frame(face_message("alice")).value()});
  const auto path = dir / "faces_only.avrec";
  ASSERT_TRUE(schema::write_recording(path, r));
  Result<FrameSource> src = FrameSource::open(replay_spec(path));
  ASSERT_FALSE(src);
  EXPECT_TRUE(contains(src.error().message(), "faces_only.avrec")) << src.error().message();
  EXPECT_TRUE(contains(src.error().message(), "no texture messages")) << src.error().message();
}

TEST(FrameSourceReplay, ADamagedJpegNamesTheFileAndTheMessage) {
  testing::ScratchDir dir;
  schema::Recording r;
  r.header.patterns = {"avateer.lab.*.*"};
  r.messages.push_back({"avateer.lab.alice.texture", 0, texture_message("alice", jpeg_of(solid(16, 16, {5, 5, 5})))});
  r.messages.push_back({"avateer.lab.alice.face", 1, schema::encode_face_frame(face_message("alice")).value()});
  std::vector<std::uint8_t> broken = {0xFF, 0xD8, 0xFF, 0xE0, 'n', 'o', 't', ' ', 'a', ' ', 'j', 'p', 'e', 'g'};
  r.messages.push_back({"avateer.lab.alice.texture", 2, texture_message("alice", broken)});
  const auto path = dir / "broken.avrec";
  ASSERT_TRUE(schema::write_recording(path, r));
  Result<FrameSource> src = FrameSource::open(replay_spec(path));
  ASSERT_TRUE(src) << src.error().message();
  Result<std::optional<Frame>> first = src->next();
  ASSERT_TRUE(first) << first.error().message();
  ASSERT_TRUE(first->has_value());
  Result<std::optional<Frame>> bad = src->next();
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().kind(), ErrorKind::kParse);
  EXPECT_TRUE(contains(bad.error().message(), "broken.avrec")) << bad.error().message();
  EXPECT_TRUE(contains(bad.error().message(), "messages[2]")) << bad.error().message();
  Result<std::optional<Frame>> after = src->next();
  ASSERT_TRUE(after);
  EXPECT_FALSE(after->has_value());
}

TEST(FrameSourceReplay, AMissingOrDamagedRecordingIsAnError) {
  testing::ScratchDir dir;
  Result<FrameSource> missing = FrameSource::open(replay_spec(dir / "none.avrec"));
  ASSERT_FALSE(missing);
  EXPECT_TRUE(contains(missing.error().message(), "none.avrec")) << missing.error().message();
  write_bytes(dir / "junk.avrec", "this is not a recording at all");
  Result<FrameSource> junk = FrameSource::open(replay_spec(dir / "junk.avrec"));
  ASSERT_FALSE(junk);
  EXPECT_TRUE(contains(junk.error().message(), "junk.avrec")) << junk.error().message();
}

// ---- cameras (none on this machine: the error paths) ------------------------------------------

void expect_camera_io_error(const std::string& device, const std::string& named) {
  SCOPED_TRACE(device);
  Result<SourceSpec> spec = parse_camera_device(device);
  ASSERT_TRUE(spec) << spec.error().message();
  Result<FrameSource> src = FrameSource::open(*spec);
  ASSERT_FALSE(src) << "a camera opened at " << device;
  EXPECT_EQ(src.error().kind(), ErrorKind::kIo) << src.error().message();
  EXPECT_TRUE(contains(src.error().message(), named)) << src.error().message();
  EXPECT_TRUE(contains(src.error().message(), "camera")) << src.error().message();
}

TEST(FrameSourceCamera, AMissingCameraIsAClearIoError) {
  if (std::filesystem::exists("/dev/video99")) GTEST_SKIP() << "this machine has a /dev/video99";
  expect_camera_io_error("99", "/dev/video99");
  expect_camera_io_error("/dev/video99", "/dev/video99");
}

TEST(FrameSourceCamera, NotACameraIsAClearIoError) {
  if (std::filesystem::exists("/dev/null")) expect_camera_io_error("/dev/null", "/dev/null");
  testing::ScratchDir dir;
  write_bytes(dir / "fake_video0", "a regular file");
  expect_camera_io_error((dir / "fake_video0").string(), "fake_video0");
  expect_camera_io_error(dir.path().string(), dir.path().string());  // a folder
}

TEST(FrameSourceCamera, RequestedModeIsCheckedBeforeTheDevice) {
  SourceSpec spec = parse_camera_device("99").value();
  spec.width = -640;
  Result<FrameSource> src = FrameSource::open(spec);
  ASSERT_FALSE(src);
  EXPECT_EQ(src.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(src.error().field(), "width");
}

TEST(FrameSourceCamera, ParseCameraDevice) {
  Result<SourceSpec> zero = parse_camera_device("0");
  ASSERT_TRUE(zero) << zero.error().message();
  EXPECT_EQ(zero->kind, Kind::kCamera);
  EXPECT_EQ(zero->device, "0");
  EXPECT_TRUE(zero->path.empty());
  Result<SourceSpec> path = parse_camera_device("/dev/video2");
  ASSERT_TRUE(path) << path.error().message();
  EXPECT_EQ(path->device, "/dev/video2");
  EXPECT_TRUE(parse_camera_device("255"));
  EXPECT_TRUE(parse_camera_device("/dev/v4l/by-id/usb-cam-video-index0"));
  for (const char* bad : {"", "-1", "256", "99999999999999", "video0", "1x", " 0", "0 ", "dev/video0", "+1"}) {
    Result<SourceSpec> r = parse_camera_device(bad);
    ASSERT_FALSE(r) << "'" << bad << "' was taken for a camera";
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
    EXPECT_TRUE(contains(r.error().message(), "/dev/video0")) << r.error().message();  // says what it expected
  }
}

// ---- specs, videos, moves ----------------------------------------------------------------------

TEST(FrameSourceSpec, FieldsThatDoNotApplyAreRefused) {
  SourceSpec video;
  video.kind = Kind::kVideo;
  video.path = "x.mp4";
  EXPECT_TRUE(validate(video));
  SourceSpec v = video;
  v.width = 640;
  EXPECT_EQ(validate(v).error().field(), "width");
  v = video;
  v.fps = 30;
  EXPECT_EQ(validate(v).error().field(), "fps");
  v = video;
  v.user = "alice";
  EXPECT_EQ(validate(v).error().field(), "user");
  v = video;
  v.device = "0";
  EXPECT_EQ(validate(v).error().field(), "device");
  v = video;
  v.path.clear();
  EXPECT_EQ(validate(v).error().field(), "path");

  SourceSpec images = images_spec("shots");
  images.fps = std::nan("");
  EXPECT_EQ(validate(images).error().field(), "fps");
  images.fps = -1;
  EXPECT_EQ(validate(images).error().field(), "fps");
  SourceSpec replay = replay_spec("r.avrec", "no spaces allowed");
  EXPECT_EQ(validate(replay).error().field(), "user");
  SourceSpec camera;
  EXPECT_EQ(validate(camera).error().field(), "device");  // a camera needs a device
  camera.device = "0";
  camera.path = "x";
  EXPECT_EQ(validate(camera).error().field(), "path");
  EXPECT_STREQ(to_string(Kind::kReplay), "replay");
}

TEST(FrameSourceVideo, AMissingVideoIsAnIoErrorNamingIt) {
  SourceSpec spec;
  spec.kind = Kind::kVideo;
  spec.path = "/nonexistent/clip.mp4";
  Result<FrameSource> src = FrameSource::open(spec);
  ASSERT_FALSE(src);
  EXPECT_EQ(src.error().kind(), ErrorKind::kIo);
  EXPECT_TRUE(contains(src.error().message(), "clip.mp4")) << src.error().message();
}

TEST(FrameSourceMove, AMovedSourceKeepsReading) {
  testing::ScratchDir dir;
  for (int i = 0; i < 2; ++i) write_image(dir / ("f" + std::to_string(i) + ".png"), solid(4, 4, {0, 0, 0}));
  Result<FrameSource> src = FrameSource::open(images_spec(dir.path()));
  ASSERT_TRUE(src) << src.error().message();
  ASSERT_TRUE(src->next());
  FrameSource moved = std::move(src).value();
  EXPECT_EQ(moved.frames_read(), 1);
  Result<std::optional<Frame>> f = moved.next();
  ASSERT_TRUE(f) << f.error().message();
  ASSERT_TRUE(f->has_value());
  EXPECT_EQ((*f)->index, 1);
  EXPECT_EQ(moved.info().frame_count, 2);
}

}  // namespace
}  // namespace avateer::tracker
