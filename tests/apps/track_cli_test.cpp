// avateer-track end to end: its inputs, outputs and bad input (label: data, and net for the run
// that publishes through the private server it starts).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <sstream>

#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "run_program.h"
#include "testing.h"

namespace avateer {
namespace {

namespace fs = std::filesystem;
using avateer::testing::describe;
using avateer::testing::run_program;
using avateer::testing::ScratchDir;

const std::string kTrack = AVATEER_TRACK_BIN;

// "Without --model" must mean the embedded default whatever this machine has installed at the
// default model path (tracker/model_path.h): every run here sees a path that does not exist,
// unless a test sets its own.
class NoInstalledModel : public ::testing::Environment {
 public:
  void SetUp() override { ::setenv("AVATEER_FACE_MODEL", "/nonexistent/avateer-test/face.avtm", 1); }
};
const ::testing::Environment* const kNoInstalledModel = ::testing::AddGlobalTestEnvironment(new NoInstalledModel);

struct DumpLine {
  long long frame = -1;
  int found = -1;
  std::vector<double> xy;
};

std::vector<DumpLine> read_dump(const fs::path& p) {
  std::ifstream in(p);
  std::vector<DumpLine> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    DumpLine d;
    s >> d.frame >> d.found;
    double v;
    while (s >> v) d.xy.push_back(v);
    out.push_back(std::move(d));
  }
  return out;
}

// The jitter of a dump's 68 points (RMS second difference, % of the outer-eye-corner distance).
double dump_jitter(const std::vector<DumpLine>& d) {
  double sum = 0;
  long long n = 0;
  for (std::size_t t = 1; t + 1 < d.size(); ++t) {
    if (d[t - 1].found != 1 || d[t].found != 1 || d[t + 1].found != 1) continue;
    const auto& b = d[t].xy;
    const double iod = std::hypot(b[72] - b[90], b[73] - b[91]);
    for (std::size_t k = 0; k < 136; ++k) {
      const double dd = d[t + 1].xy[k] - 2 * b[k] + d[t - 1].xy[k];
      sum += dd * dd / (iod * iod);
    }
    n += 68;
  }
  return 100 * std::sqrt(sum / static_cast<double>(n));
}

TEST(TrackCli, AMissingCameraIsAClearError) {
  ScratchDir dir;
  for (const std::string cam : {"99", "/dev/video99"}) {
    const auto r = run_program(kTrack, {"--camera", cam, "--offline"}, dir.path());
    ASSERT_TRUE(r.exited) << describe(r);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("camera"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("video99"), std::string::npos) << r.err;
  }
}

TEST(TrackCli, ACorruptVideoIsAClearError) {
  ScratchDir dir;
  std::mt19937 rng(3);
  std::string junk(100000, '\0');
  for (char& c : junk) c = static_cast<char>(rng());
  std::ofstream(dir / "junk.mp4", std::ios::binary) << junk;
  const auto r = run_program(kTrack, {"--video", (dir / "junk.mp4").string(), "--offline"}, dir.path());
  ASSERT_TRUE(r.exited) << describe(r);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("junk.mp4"), std::string::npos) << r.err;
  const auto none = run_program(kTrack, {"--video", (dir / "none.mp4").string(), "--offline"}, dir.path());
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.err.find("none.mp4"), std::string::npos) << none.err;
}

// A video cut short mid-stream: the frames before the cut are tracked and written, then the run
// ends with a message naming the file, exit status 2, and the dump complete up to there.
TEST(TrackCli, ATruncatedVideoEndsTheRunCleanly) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  ScratchDir dir;
  {
    cv::VideoCapture in(video.string());
    cv::VideoWriter out((dir / "clip.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(360, 288));
    ASSERT_TRUE(out.isOpened());
    cv::Mat f;
    for (int i = 0; i < 60 && in.read(f); ++i) out.write(f);
  }
  std::ifstream in(dir / "clip.avi", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "cut.avi", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto r =
      run_program(kTrack, {"--video", (dir / "cut.avi").string(), "--offline", "--dump-landmarks", (dir / "cut.txt").string()}, dir.path());
  ASSERT_TRUE(r.exited) << describe(r);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("cut.avi"), std::string::npos) << r.err;
  const auto lines = read_dump(dir / "cut.txt");
  EXPECT_GE(lines.size(), 20u);
  EXPECT_LT(lines.size(), 60u);
  EXPECT_NE(r.out.find("frames " + std::to_string(lines.size())), std::string::npos) << r.out;
}

TEST(TrackCli, ImagesDumpAndTheFilter) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  ScratchDir dir;
  // The first 60 frames as a folder of images.
  fs::create_directories(dir / "frames");
  cv::VideoCapture in(video.string());
  cv::Mat f;
  for (int i = 0; i < 60 && in.read(f); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "f%03d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / "frames" / name).string(), f));
  }
  const auto filtered =
      run_program(kTrack, {"--images", (dir / "frames").string(), "--offline", "--dump-landmarks", (dir / "on.txt").string()}, dir.path());
  const auto raw = run_program(
      kTrack, {"--images", (dir / "frames").string(), "--offline", "--no-filter", "--dump-landmarks", (dir / "off.txt").string()}, dir.path());
  ASSERT_EQ(filtered.status, 0) << filtered.err;
  ASSERT_EQ(raw.status, 0) << raw.err;
  EXPECT_NE(filtered.err.find("dlib 68-point predictor"), std::string::npos) << filtered.err;  // which source runs
  EXPECT_NE(filtered.out.find("frames 60"), std::string::npos) << filtered.out;
  EXPECT_NE(filtered.out.find("losses 0"), std::string::npos) << filtered.out;
  EXPECT_NE(filtered.out.find("re-detections 0"), std::string::npos) << filtered.out;
  const auto on = read_dump(dir / "on.txt"), off = read_dump(dir / "off.txt");
  ASSERT_EQ(on.size(), 60u);
  ASSERT_EQ(off.size(), 60u);
  for (std::size_t i = 0; i < on.size(); ++i) {
    EXPECT_EQ(on[i].frame, static_cast<long long>(i));
    EXPECT_EQ(on[i].found, 1);
    ASSERT_EQ(on[i].xy.size(), 136u);
    for (std::size_t k = 0; k < 136; ++k) EXPECT_TRUE(on[i].xy[k] >= 0 && on[i].xy[k] < (k % 2 == 0 ? 360 : 288)) << k;
  }
  EXPECT_EQ(on[0].xy, off[0].xy);  // the first sample passes through the filter
  EXPECT_LT(dump_jitter(on), 0.5 * dump_jitter(off));
}

TEST(TrackCli, PublishesThroughItsOwnServerRecordsAndReplays) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  ScratchDir dir;
  const auto r = run_program(kTrack,
                             {"--video", video.string(), "--max-frames", "30", "--user", "alice", "--room", "lab", "--record",
                              (dir / "alice.avrec").string(), "--weight", "caricature=0.5"},
                             dir.path());
  ASSERT_TRUE(r.exited) << describe(r);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("publishing on avateer.lab.alice.face"), std::string::npos) << r.err;
  auto rec = schema::read_recording(dir / "alice.avrec");
  ASSERT_TRUE(rec) << rec.error().message();
  int faces = 0, textures = 0;
  ASSERT_FALSE(rec->messages.empty());
  EXPECT_EQ(rec->messages.front().subject, "avateer.lab.alice.announce");  // a replay announces too
  for (const auto& m : rec->messages) {
    faces += m.subject == "avateer.lab.alice.face";
    textures += m.subject == "avateer.lab.alice.texture";
    if (m.subject != "avateer.lab.alice.face") continue;
    auto f = schema::decode_face_frame(m.payload, m.subject);
    ASSERT_TRUE(f) << f.error().message();
    EXPECT_EQ(f->sequence, static_cast<std::uint64_t>(faces - 1));
    ASSERT_FALSE(f->weights.empty());
    EXPECT_EQ(f->weights.back(), (schema::NamedWeight{"caricature", 0.5f}));  // --weight, carried
  }
  EXPECT_EQ(faces, 30);
  EXPECT_GE(textures, 6);
  const auto replay =
      run_program(kTrack, {"--replay", (dir / "alice.avrec").string(), "--offline", "--dump-landmarks", (dir / "replay.txt").string()}, dir.path());
  ASSERT_EQ(replay.status, 0) << replay.err;
  const auto lines = read_dump(dir / "replay.txt");
  EXPECT_EQ(lines.size(), static_cast<std::size_t>(textures));
  for (const auto& l : lines) EXPECT_EQ(l.found, 1);
}

TEST(TrackCli, ABadWeightIsRefusedBeforeAnythingRuns) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  ScratchDir dir;
  const auto r = run_program(kTrack, {"--video", video.string(), "--max-frames", "3", "--user", "alice", "--room", "lab", "--weight", "bad-name=0.5"},
                             dir.path());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("extra_weights[0].name"), std::string::npos) << r.err;
}

// Without --model: the trained model at the default path when there is one, said so; a damaged
// one is an error naming it; none, the embedded default, said so.
TEST(TrackCli, UsesTheInstalledModelWhenThereIsOne) {
  AVATEER_REQUIRE_DATA(video, "video/fgnet_talking_face/franck.mp4");
  AVATEER_REQUIRE_DATA(lfpw, "faces68/lfpw");
  ScratchDir dir;
  fs::create_directories(dir / "frames");
  cv::VideoCapture in(video.string());
  cv::Mat f;
  for (int i = 0; i < 3 && in.read(f); ++i) ASSERT_TRUE(cv::imwrite((dir / "frames" / ("f" + std::to_string(i) + ".png")).string(), f));
  const fs::path model = dir / "installed" / "face.avtm";
  fs::create_directories(model.parent_path());
  const auto train = run_program(AVATEER_TRAIN_BIN, {"--out", model.string(), "--flip", lfpw.string()}, dir.path());
  ASSERT_EQ(train.status, 0) << train.err;
  ::setenv("AVATEER_FACE_MODEL", model.string().c_str(), 1);
  // The path it looks at, as scripts/demo asks for it to install a model there.
  const auto where = run_program(kTrack, {"--print-model-path"}, dir.path());
  EXPECT_EQ(where.status, 0) << where.err;
  EXPECT_EQ(where.out, model.string() + "\n");
  const auto r = run_program(kTrack, {"--images", (dir / "frames").string(), "--offline"}, dir.path());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("using the trained model " + model.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("avateer model"), std::string::npos) << r.err;
  // A damaged file at the path: an error naming it, not a silent fallback.
  { std::ofstream(dir / "junk.avtm") << "not a model"; }
  ::setenv("AVATEER_FACE_MODEL", (dir / "junk.avtm").string().c_str(), 1);
  const auto junk = run_program(kTrack, {"--images", (dir / "frames").string(), "--offline"}, dir.path());
  EXPECT_EQ(junk.status, 1);
  EXPECT_NE(junk.err.find("junk.avtm"), std::string::npos) << junk.err;
  ::setenv("AVATEER_FACE_MODEL", "/nonexistent/avateer-test/face.avtm", 1);
  const auto none = run_program(kTrack, {"--images", (dir / "frames").string(), "--offline"}, dir.path());
  EXPECT_EQ(none.status, 0) << none.err;
  EXPECT_NE(none.err.find("no trained model at /nonexistent/avateer-test/face.avtm"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("dlib 68-point predictor"), std::string::npos) << none.err;
}

TEST(TrackCli, NeedsAUserAndRoomToPublish) {
  ScratchDir dir;
  const auto r = run_program(kTrack, {"--images", dir.path().string()}, dir.path());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--user"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace avateer
