// The delta-Rice codings of FaceFrame landmarks (landmark_packing.h): chosen when shorter, exact
// round trips within the RMS target, and every damaged field refused with its name.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "avateer/data_schema/landmark_packing.h"
#include "avateer/data_schema/wire.h"
#include "testing.h"

namespace {

using namespace avateer::schema;

// A committed file's bytes (a fuzz seed).
std::vector<std::uint8_t> file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A face-like grid in row order (as template vertices are): rows x cols points `size` px across.
Eigen::MatrixX2d grid(int rows, int cols, double size) {
  Eigen::MatrixX2d p(rows * cols, 2);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double u = static_cast<double>(c) / (cols - 1) - 0.5, v = static_cast<double>(r) / (rows - 1) - 0.5;
      p.row(r * cols + c) << 640 + size * u * (1 - 0.3 * v * v), 360 + 1.2 * size * v + 8 * std::sin(3 * u);
    }
  }
  return p;
}

double rms(const Eigen::MatrixX2d& a, const Eigen::MatrixX2d& b) { return std::sqrt((a - b).array().square().mean()); }

TEST(LandmarkCoding, OrderedPointsTakeADeltaRiceCodingWithinTheTarget) {
  const Eigen::MatrixX2d p = grid(20, 25, 300);
  PackingReport rep;
  auto packed = pack_landmarks(p, 0.05, &rep);
  ASSERT_TRUE(packed) << packed.error().message();
  EXPECT_NE(packed->coding, LandmarkCoding::kFixed);
  const std::size_t fixed_bytes = (p.rows() * (packed->bits_x + packed->bits_y) + 7) / 8;
  EXPECT_LT(packed->data.size(), fixed_bytes * 3 / 4) << "delta coding saves at least a quarter here";
  auto back = unpack_landmarks(*packed);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_LE(std::sqrt((back->col(0) - p.col(0)).array().square().mean()), 0.05);
  EXPECT_LE(std::sqrt((back->col(1) - p.col(1)).array().square().mean()), 0.05);
  EXPECT_LE(rms(*back, p), 0.05);
}

TEST(LandmarkCoding, ScatteredPointsKeepFixedWidth) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1000);
  Eigen::MatrixX2d p(400, 2);
  for (Eigen::Index i = 0; i < p.rows(); ++i) p.row(i) << u(rng), u(rng);
  auto packed = pack_landmarks(p);
  ASSERT_TRUE(packed);
  EXPECT_EQ(packed->coding, LandmarkCoding::kFixed);
  EXPECT_LE(rms(unpack_landmarks(*packed).value(), p), 0.05);
}

TEST(LandmarkCoding, ThroughAFaceFrame) {
  FaceFrame f;
  f.user = "alice";
  f.image_width = 1280;
  f.image_height = 720;
  f.template_id = "avateer-default";
  f.landmarks = grid(20, 25, 300);
  auto bytes = encode_face_frame(f);
  ASSERT_TRUE(bytes) << bytes.error().message();
  auto back = decode_face_frame(*bytes, "avateer.lab.alice.face");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_LE(rms(back->landmarks, f.landmarks), 0.05);
  std::printf("500 ordered landmarks, 300 px: %zu bytes\n", bytes->size());
  EXPECT_LE(bytes->size(), 1536u);
  // The fuzz seed of this coding (AVATEER_WRITE_SEED_CORPUS=1 writes it; commit it). The committed
  // seed must decode with today's reader to the same points: a seed written under an older coding
  // rule (once "landmark 6 decodes outside its box") would only exercise the refusal path.
  const auto seed = avateer::testing::source_root() / "fuzz" / "corpus" / "face_frame" / "delta_rice.bin";
  if (const char* w = std::getenv("AVATEER_WRITE_SEED_CORPUS"); w && std::string(w) == "1") {
    std::ofstream(seed, std::ios::binary).write(reinterpret_cast<const char*>(bytes->data()), static_cast<std::streamsize>(bytes->size()));
  }
  auto seeded = decode_face_frame(file_bytes(seed), seed.string());
  ASSERT_TRUE(seeded) << seed << ": " << seeded.error().message() << " (regenerate it: AVATEER_WRITE_SEED_CORPUS=1)";
  EXPECT_LE(rms(seeded->landmarks, f.landmarks), 0.05);
}

TEST(LandmarkCoding, DamagedCodesAreRefusedWithTheField) {
  const PackedLandmarks good = pack_landmarks(grid(10, 10, 200)).value();
  ASSERT_NE(good.coding, LandmarkCoding::kFixed);
  auto refused = [](PackedLandmarks p, const std::string& field) {
    auto r = unpack_landmarks(p);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().field(), field) << r.error().message();
  };
  PackedLandmarks p = good;
  p.coding = static_cast<LandmarkCoding>(7);
  refused(p, "landmarks.coding");
  p = good;
  p.rice_k_x = static_cast<std::uint8_t>(p.bits_x + 1);
  refused(p, "landmarks.rice_k");
  p = good;
  p.data.pop_back();  // ends inside a value
  refused(p, "landmarks.data");
  p = good;
  p.data.push_back(0);  // a byte after the last value
  refused(p, "landmarks.data");
  p = good;
  p.data.assign(p.data.size(), 0xff);  // escapes everywhere: values far outside the box
  refused(p, "landmarks.data");
  p = good;
  p.data.resize(1);  // far too short
  refused(p, "landmarks.data");
  // Every single-bit flip either decodes to points inside the box or is refused; never a crash.
  for (std::size_t i = 0; i < good.data.size() * 8; ++i) {
    p = good;
    p.data[i / 8] ^= static_cast<std::uint8_t>(1u << (i % 8));
    auto r = unpack_landmarks(p);
    if (r) {
      EXPECT_GE(r->col(0).minCoeff(), good.origin_x - 1e-3);
      EXPECT_LE(r->col(0).maxCoeff(), good.origin_x + good.extent_x + 1e-3);
    }
  }
}

}  // namespace

namespace {

// A smooth row (second-order coding wins) with one point thrown across the box and back: its
// second-order residuals reach about twice the axis's range and must survive the escape.
TEST(LandmarkCoding, AJumpAcrossTheBoxSurvivesTheSecondOrderEscape) {
  Eigen::MatrixX2d p = grid(20, 25, 300);
  p.row(200) << p.col(0).minCoeff(), p.col(1).maxCoeff();
  p.row(201) << p.col(0).maxCoeff(), p.col(1).minCoeff();
  PackingReport rep;
  auto packed = pack_landmarks(p, 0.05, &rep);
  ASSERT_TRUE(packed) << packed.error().message();
  EXPECT_NE(packed->coding, LandmarkCoding::kFixed);
  auto back = unpack_landmarks(*packed);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_LE(rms(*back, p), 0.05);
  EXPECT_LT((*back - p).cwiseAbs().maxCoeff(), 0.5);
}

}  // namespace
