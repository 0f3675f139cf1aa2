// FrameSource over the real face video and its stills (label: data; skips without ../shared/data).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "avateer/tracker/frame_source.h"
#include "testing.h"

namespace avateer::tracker {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

SourceSpec video_spec(const std::filesystem::path& path) {
  SourceSpec spec;
  spec.kind = SourceSpec::Kind::kVideo;
  spec.path = path;
  return spec;
}

TEST(FrameSourceData, FranckVideoFirst50FramesWithIncreasingTimes) {
  AVATEER_REQUIRE_DATA(path, "video/fgnet_talking_face/franck.mp4");
  Result<FrameSource> src = FrameSource::open(video_spec(path));
  ASSERT_TRUE(src) << src.error().message();
  EXPECT_EQ(src->info().kind, SourceSpec::Kind::kVideo);
  EXPECT_FALSE(src->info().live);
  EXPECT_EQ(src->info().width, 360);
  EXPECT_EQ(src->info().height, 288);
  EXPECT_NEAR(src->info().fps, 24.0, 0.01);
  EXPECT_NEAR(static_cast<double>(src->info().frame_count), 4800, 2);
  EXPECT_TRUE(contains(src->info().name, "franck.mp4")) << src->info().name;
  std::int64_t last_time = -1;
  for (int i = 0; i < 50; ++i) {
    Result<std::optional<Frame>> f = src->next();
    ASSERT_TRUE(f) << f.error().message();
    ASSERT_TRUE(f->has_value()) << "the video ended at frame " << i;
    EXPECT_EQ((*f)->index, i);
    EXPECT_GT((*f)->capture_time_ns, last_time) << "frame " << i;
    last_time = (*f)->capture_time_ns;
    EXPECT_EQ((*f)->image.type(), CV_8UC3);
    EXPECT_EQ((*f)->image.cols, 360);
    EXPECT_EQ((*f)->image.rows, 288);
  }
  // Frame 49 is shown at 49 / fps seconds (the first frame's timestamp is at most one frame in).
  EXPECT_NEAR(last_time * 1e-9, 49 / src->info().fps, 1.0 / src->info().fps + 1e-3);
}

TEST(FrameSourceData, ATruncatedVideoEndsWithAnErrorNamingTheFile) {
  AVATEER_REQUIRE_DATA(path, "video/fgnet_talking_face/franck.mp4");
  testing::ScratchDir dir;
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut = dir / "cut_franck.mp4";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 3));
  Result<FrameSource> src = FrameSource::open(video_spec(cut));
  if (!src) {
    // The container's index was cut off: refused at open, naming the file.
    EXPECT_TRUE(contains(src.error().message(), "cut_franck.mp4")) << src.error().message();
    return;
  }
  std::int64_t frames = 0;
  while (true) {
    Result<std::optional<Frame>> f = src->next();
    if (!f) {
      EXPECT_TRUE(contains(f.error().message(), "cut_franck.mp4")) << f.error().message();
      EXPECT_TRUE(contains(f.error().message(), "frame")) << f.error().message();
      break;
    }
    ASSERT_TRUE(f->has_value()) << "a truncated video ended as if complete after " << frames << " frames";
    ++frames;
  }
  EXPECT_GT(frames, 0);
  EXPECT_LT(frames, 4800);
  Result<std::optional<Frame>> after = src->next();
  ASSERT_TRUE(after);
  EXPECT_FALSE(after->has_value());
}

TEST(FrameSourceData, RandomBytesNamedMp4GiveAClearError) {
  testing::ScratchDir dir;
  std::mt19937 rng(20240601);
  std::string noise(64 * 1024, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xFF);
  const auto fake = dir / "noise.mp4";
  std::ofstream(fake, std::ios::binary) << noise;
  Result<FrameSource> src = FrameSource::open(video_spec(fake));
  if (src) {
    // Should FFmpeg ever take noise for a stream, reading it must still end in an error.
    Result<std::optional<Frame>> f = src->next();
    ASSERT_FALSE(f && f->has_value()) << "decoded a frame from random bytes";
    if (!f) {
      EXPECT_TRUE(contains(f.error().message(), "noise.mp4")) << f.error().message();
    }
    return;
  }
  EXPECT_EQ(src.error().kind(), ErrorKind::kIo);
  EXPECT_TRUE(contains(src.error().message(), "noise.mp4")) << src.error().message();
}

TEST(FrameSourceData, FranckStillsReadAsAnImageFolder) {
  AVATEER_REQUIRE_DATA(stills, "video/fgnet_talking_face");
  testing::ScratchDir dir;
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(stills)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("franck_", 0) == 0 && entry.path().extension() == ".jpg") {
      std::filesystem::copy_file(entry.path(), dir / name);
      names.push_back(name);
    }
  }
  ASSERT_EQ(names.size(), 11u) << "expected the 11 franck_*.jpg stills in " << stills;
  std::sort(names.begin(), names.end());
  std::ofstream(dir / "README.txt") << "copied for the test";

  SourceSpec spec;
  spec.kind = SourceSpec::Kind::kImages;
  spec.path = dir.path();
  Result<FrameSource> src = FrameSource::open(spec);
  ASSERT_TRUE(src) << src.error().message();
  EXPECT_EQ(src->info().frame_count, 11);
  std::int64_t count = 0;
  while (true) {
    Result<std::optional<Frame>> f = src->next();
    ASSERT_TRUE(f) << f.error().message();
    if (!f->has_value()) break;
    SCOPED_TRACE(names[static_cast<std::size_t>(count)]);
    EXPECT_EQ((*f)->index, count);
    EXPECT_EQ((*f)->capture_time_ns, count * 40'000'000);
    EXPECT_EQ((*f)->image.type(), CV_8UC3);
    EXPECT_EQ((*f)->image.cols, 720);
    EXPECT_EQ((*f)->image.rows, 576);
    ++count;
  }
  EXPECT_EQ(count, 11);
}

}  // namespace
}  // namespace avateer::tracker
