// avateer-annotate auto / flip run as a user runs them, on synthetic photos with .pts in a scratch
// folder: --out writes there and nothing beside the photos; bad input (a truncated .pts, a .pts of
// 5 points, an image of garbage bytes) is reported by name and counted while the others are
// written; a read-only folder and the shared data are refused without --out.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/ibug_pts.h"
#include "run_program.h"
#include "testing.h"

namespace avateer::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The default template's 68 correspondence vertices seen from the front, about 150 px wide.
Eigen::MatrixX2d face_points(double dx) {
  const face::FaceTemplate t = face::generate_default_template();
  const double width = t.neutral.col(0).maxCoeff() - t.neutral.col(0).minCoeff();
  Eigen::MatrixX2d p(68, 2);
  for (int i = 0; i < 68; ++i) {
    const Eigen::Vector3d v = t.neutral.row(t.manifest.ibug68[static_cast<std::size_t>(i)]);
    p.row(i) << 160 + dx + 150 * v.x() / width, 150 - 150 * v.y() / width;
  }
  return p;
}

// Every file of a folder with its size and modification time: what "nothing written" compares.
std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> listing(const fs::path& dir) {
  std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> out;
  for (const auto& e : fs::directory_iterator(dir)) out[e.path().filename().string()] = {e.file_size(), e.last_write_time()};
  return out;
}

// photos/: two good faces, a truncated .pts, a .pts of 5 points, an image of garbage bytes.
fs::path make_photos(const ScratchDir& dir) {
  const fs::path photos = dir / "photos";
  fs::create_directories(photos);
  for (const auto& [name, dx] : {std::pair{"good_1", 0.0}, {"good_2", 12.0}, {"cut", 0.0}, {"five", 0.0}}) {
    EXPECT_TRUE(cv::imwrite((photos / (std::string(name) + ".png")).string(), cv::Mat(300, 320, CV_8UC3, cv::Scalar(90, 110, 130))));
    if (std::string(name).starts_with("good")) {
      EXPECT_TRUE(schema::write_pts(photos / (std::string(name) + ".pts"), face_points(dx)));
    }
  }
  std::ofstream(photos / "cut.pts") << "version: 1\nn_points: 68\n{\n1 2\n3 4\n";
  std::ofstream(photos / "five.pts") << "version: 1\nn_points: 5\n{\n1 2\n3 4\n5 6\n7 8\n9 10\n}\n";
  std::ofstream(photos / "garbage.jpg") << "\xff\xd8 these are not the bytes of a JPEG";
  EXPECT_TRUE(schema::write_pts(photos / "garbage.pts", face_points(0)));
  return photos;
}

TEST(AnnotateCli, AutoAndFlipWithOutWriteThereAndCountBadInput) {
  ScratchDir dir;
  const fs::path photos = make_photos(dir), out = dir / "dense";
  const auto before = listing(photos);

  const ProgramRun a = run_program(AVATEER_ANNOTATE_BIN, {"auto", "--source", "pts", "--out", out.string(), photos.string()}, dir.path());
  EXPECT_EQ(describe(a), "exited with 1") << "problems make the status 1, after the others are written\n" << a.out << a.err;
  EXPECT_NE(a.out.find("2 annotations written (2 faces; 2 from their .pts"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("3 problems"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("s per face"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("densify_rms_px"), std::string::npos) << a.out;
  for (const char* name : {"cut.pts", "five.pts", "garbage.jpg"}) EXPECT_NE(a.err.find(name), std::string::npos) << name << ": " << a.err;
  EXPECT_EQ(listing(photos), before) << "nothing written beside the photos";
  ASSERT_TRUE(fs::is_regular_file(out / "good_1.avateer.json"));
  EXPECT_TRUE(fs::is_regular_file(out / "good_2.avateer.json"));
  EXPECT_FALSE(fs::exists(out / "cut.avateer.json"));
  const json ann = json::parse(std::ifstream(out / "good_1.avateer.json"), nullptr, false);
  ASSERT_TRUE(ann.is_object());
  const fs::path image = out / ann["image"]["path"].get<std::string>();
  ASSERT_TRUE(fs::exists(image)) << image;
  EXPECT_EQ(fs::canonical(image), fs::canonical(photos / "good_1.png")) << "image.path resolves from the annotation's folder";
  EXPECT_EQ(ann["template"]["vertex_count"].get<int>(), face::generate_default_template().vertex_count());

  const ProgramRun f = run_program(AVATEER_ANNOTATE_BIN, {"flip", "--out", out.string(), photos.string()}, dir.path());
  EXPECT_EQ(describe(f), "exited with 0") << f.out << f.err;
  EXPECT_NE(f.out.find("flip: 2 mirrored photos and annotations written"), std::string::npos) << f.out;
  EXPECT_EQ(listing(photos), before) << "nothing written beside the photos";
  EXPECT_TRUE(fs::is_regular_file(out / "good_1_flip.png"));
  const json flipped = json::parse(std::ifstream(out / "good_2_flip.avateer.json"), nullptr, false);
  ASSERT_TRUE(flipped.is_object());
  EXPECT_EQ(flipped["image"]["path"].get<std::string>(), "good_2_flip.png");

  // Again: kept, not refitted.
  const ProgramRun again = run_program(AVATEER_ANNOTATE_BIN, {"auto", "--out", out.string(), photos.string()}, dir.path());
  EXPECT_NE(again.out.find("2 kept"), std::string::npos) << again.out;
}

TEST(AnnotateCli, WithoutOutWritesBesideThePhotosButNeverIntoReadOnlyOrSharedData) {
  ScratchDir dir;
  const fs::path photos = make_photos(dir);
  const ProgramRun beside = run_program(AVATEER_ANNOTATE_BIN, {"auto", photos.string()}, dir.path());
  EXPECT_EQ(describe(beside), "exited with 1") << beside.err;
  EXPECT_TRUE(fs::is_regular_file(photos / "good_1.avateer.json")) << "as before: beside the photos";

  // A folder without write permission (root could write there anyway: the mode decides).
  const fs::path locked = dir / "locked";
  fs::create_directories(locked);
  fs::copy_file(photos / "good_1.png", locked / "good_1.png");
  fs::copy_file(photos / "good_1.pts", locked / "good_1.pts");
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                              fs::perms::others_exec);
  const ProgramRun ro = run_program(AVATEER_ANNOTATE_BIN, {"auto", locked.string()}, dir.path());
  const ProgramRun ro_flip = run_program(AVATEER_ANNOTATE_BIN, {"flip", locked.string()}, dir.path());
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_NE(ro.status, 0);
  EXPECT_NE(ro.err.find("--out"), std::string::npos) << ro.err;
  EXPECT_NE(ro_flip.err.find("--out"), std::string::npos) << ro_flip.err;
  EXPECT_FALSE(fs::exists(locked / "good_1.avateer.json"));

  // The shared data ($AVATEER_SHARED_DATA here), with or without --out pointing into it.
  const fs::path shared = dir / "shared";
  fs::create_directories(shared / "faces");
  fs::copy_file(photos / "good_1.png", shared / "faces/good_1.png");
  fs::copy_file(photos / "good_1.pts", shared / "faces/good_1.pts");
  const char* old = std::getenv("AVATEER_SHARED_DATA");
  const std::string saved = old ? old : "";
  ::setenv("AVATEER_SHARED_DATA", shared.c_str(), 1);
  const ProgramRun in_shared = run_program(AVATEER_ANNOTATE_BIN, {"auto", (shared / "faces").string()}, dir.path());
  const ProgramRun out_in_shared =
      run_program(AVATEER_ANNOTATE_BIN, {"auto", "--out", (shared / "faces/../dense").string(), photos.string()}, dir.path());
  const ProgramRun out_elsewhere =
      run_program(AVATEER_ANNOTATE_BIN, {"auto", "--out", (dir / "elsewhere").string(), (shared / "faces").string()}, dir.path());
  if (old) {
    ::setenv("AVATEER_SHARED_DATA", saved.c_str(), 1);
  } else {
    ::unsetenv("AVATEER_SHARED_DATA");
  }
  EXPECT_NE(in_shared.status, 0);
  EXPECT_NE(in_shared.err.find("shared data"), std::string::npos) << in_shared.err;
  EXPECT_NE(in_shared.err.find("--out"), std::string::npos) << in_shared.err;
  EXPECT_FALSE(fs::exists(shared / "faces/good_1.avateer.json"));
  EXPECT_NE(out_in_shared.status, 0);
  EXPECT_FALSE(fs::exists(shared / "dense"));
  EXPECT_EQ(describe(out_elsewhere), "exited with 0") << out_elsewhere.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "elsewhere/good_1.avateer.json"));

  const ProgramRun bad_source = run_program(AVATEER_ANNOTATE_BIN, {"auto", "--source", "model", photos.string()}, dir.path());
  EXPECT_NE(bad_source.status, 0);
  EXPECT_NE(bad_source.err.find("--model"), std::string::npos) << bad_source.err;
}

}  // namespace
}  // namespace avateer::testing
