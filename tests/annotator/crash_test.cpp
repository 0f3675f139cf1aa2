// Crash safety of the annotator's window: kill -9 in the middle of editing loses at most 30 s of
// edits (in practice at most the recovery interval, 2 s) and never corrupts a saved annotation.
// The window runs a script of continuous vertex drags on a real photo; the test kills it by its pid.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

#include "avateer/annotator/edit_session.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/data_schema/annotation.h"
#include "run_program.h"
#include "testing.h"

namespace fs = std::filesystem;
using namespace avateer;
using Clock = fs::file_time_type::clock;  // the clock of file times, so ages compare directly

namespace {

const face::FaceTemplate& tmpl() {
  static const face::FaceTemplate t = face::generate_default_template();
  return t;
}

// A script of `n` vertex drags, one every `pause` seconds, over a few vertices of the face.
std::string editing_script(int n, double pause) {
  std::string s = "frames 3\n";
  const std::vector<int>& ibug = tmpl().manifest.ibug68;
  for (int i = 0; i < n; ++i) {
    const int v = ibug[static_cast<std::size_t>((i * 7) % 68)];
    s += "drag_vertex " + std::to_string(v) + (i % 2 ? " 3 -2" : " -2 3") + "\nsleep " + std::to_string(pause) + "\n";
  }
  return s;
}

// Waits up to `seconds` for `ready()`.
bool wait_for(const std::function<bool()>& ready, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return ready();
}

double age_seconds(const fs::path& p, Clock::time_point at) { return std::chrono::duration<double>(at - fs::last_write_time(p)).count(); }

class AnnotatorCrash : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path lfpw = avateer::testing::shared_data("faces68/lfpw");
    if (lfpw.empty()) GTEST_SKIP() << "shared data missing: " << (avateer::testing::shared_data_root() / "faces68/lfpw").string();
    fs::create_directories(photos);
    fs::copy_file(lfpw / "image_0002.png", image);
    // The auto-fit, saved, before the editing starts.
    std::ofstream(dir / "fit.txt") << "frames 3\n";
    const auto run = avateer::testing::run_program(AVATEER_ANNOTATE_BIN, {photos.string(), "--script", (dir / "fit.txt").string()}, dir.path());
    if (run.exited && run.status == 3) GTEST_SKIP() << "no window can be opened here (run under xvfb-run): " << run.err;
    ASSERT_EQ(avateer::testing::describe(run), "exited with 0") << run.out << run.err;
    auto a = schema::read_annotation(schema::annotation_path_for_image(image));
    ASSERT_TRUE(a) << a.error().message();
    fitted = a->faces.at(0);
  }

  // Starts the window editing, waits for `ready()` (the first edit on disk) plus `after` seconds,
  // kills it with SIGKILL; returns the time of the kill.
  Clock::time_point edit_then_kill(const std::function<bool()>& ready, double after, const std::vector<std::string>& extra) {
    std::ofstream(dir / "edit.txt") << editing_script(2000, 0.05);
    std::vector<std::string> args = {photos.string(), "--script", (dir / "edit.txt").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const avateer::testing::SpawnedProgram p = avateer::testing::spawn_program(AVATEER_ANNOTATE_BIN, args, dir.path());
    EXPECT_GT(p.pid, 0);
    EXPECT_TRUE(wait_for(ready, 120)) << "no edit reached the disk in 120 s";
    std::this_thread::sleep_for(std::chrono::duration<double>(after));
    const Clock::time_point killed = Clock::now();
    ::kill(p.pid, SIGKILL);
    const avateer::testing::ProgramRun run = avateer::testing::wait_program(p);
    EXPECT_EQ(avateer::testing::describe(run), "killed by signal 9") << run.out << run.err;
    return killed;
  }

  avateer::testing::ScratchDir dir;
  fs::path photos = dir / "photos";
  fs::path image = photos / "image_0002.png";
  schema::AnnotatedFace fitted;
};

TEST_F(AnnotatorCrash, KillNineLosesAtMostThirtySecondsAndCorruptsNothing) {
  const fs::path ann = schema::annotation_path_for_image(image);
  annotator::EditSession probe = annotator::EditSession::open(tmpl(), image).value();
  const fs::path recovery = probe.recovery_path();
  // Default intervals: autosave 30 s, recovery 2 s. Kill 5 s into the edits.
  const Clock::time_point killed = edit_then_kill([&] { return fs::exists(recovery); }, 5.0, {});

  // Nothing is corrupt: both files read and validate.
  auto saved = schema::read_annotation(ann);
  ASSERT_TRUE(saved) << saved.error().message();
  auto rec = schema::read_annotation(recovery);
  ASSERT_TRUE(rec) << rec.error().message();
  // What is lost is what came after the last recovery write.
  const double lost = age_seconds(recovery, killed);
  std::printf("kill -9: the recovery file was %.2f s old (edits lost at most that long)\n", lost);
  EXPECT_LE(lost, 30.0);
  EXPECT_LE(lost, 5.0) << "the recovery file is written every 2 s while there are edits";

  // Reopening recovers the edits.
  auto reopened = annotator::EditSession::open(tmpl(), image);
  ASSERT_TRUE(reopened) << reopened.error().message();
  EXPECT_TRUE(reopened->recovered());
  EXPECT_TRUE(reopened->dirty());
  EXPECT_NE(reopened->face(0).state.offsets, fitted.offsets) << "the edits are in the recovered state";
  const schema::AnnotatedFace recovered = reopened->posed(0);

  // The window reopens it the same way and saves it on quit; the recovery file goes.
  std::ofstream(dir / "reopen.txt") << "frames 3\nexpect dirty 1\n";
  const auto run = avateer::testing::run_program(AVATEER_ANNOTATE_BIN, {photos.string(), "--script", (dir / "reopen.txt").string()}, dir.path());
  ASSERT_EQ(avateer::testing::describe(run), "exited with 0") << run.out << run.err;
  EXPECT_NE(run.out.find("recovered unsaved edits"), std::string::npos) << run.out;
  EXPECT_FALSE(fs::exists(recovery));
  auto after = schema::read_annotation(ann);
  ASSERT_TRUE(after) << after.error().message();
  EXPECT_LT((after->faces.at(0).landmarks - recovered.landmarks).cwiseAbs().maxCoeff(), 1e-9);
}

// Writes as often as possible (autosave and recovery every 0.05 s) and kill at random moments:
// whatever instant the kill lands on, every file on disk is a whole, valid annotation.
TEST_F(AnnotatorCrash, KillDuringWritesNeverLeavesAPartialFile) {
  const fs::path ann = schema::annotation_path_for_image(image);
  const fs::path recovery = annotator::EditSession::open(tmpl(), image).value().recovery_path();
  std::mt19937 rng(7);
  for (int round = 0; round < 4; ++round) {
    const double after = std::uniform_real_distribution<double>(0.2, 1.5)(rng);
    const fs::file_time_type before = fs::last_write_time(ann);
    const Clock::time_point killed =
        edit_then_kill([&] { return fs::last_write_time(ann) != before; }, after, {"--autosave", "0.05", "--recovery", "0.05"});
    auto saved = schema::read_annotation(ann);
    ASSERT_TRUE(saved) << "round " << round << ": " << saved.error().message();
    EXPECT_LE(age_seconds(ann, killed), 30.0);
    if (fs::exists(recovery)) {
      auto rec = schema::read_annotation(recovery);
      ASSERT_TRUE(rec) << "round " << round << ": " << rec.error().message();
    }
  }
  auto final_state = annotator::EditSession::open(tmpl(), image);
  ASSERT_TRUE(final_state) << final_state.error().message();
  EXPECT_NE(final_state->face(0).state.offsets, fitted.offsets);
}

}  // namespace
