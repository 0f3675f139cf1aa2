// The ASM model file (model_io.h): round trips, files, every truncation and single-byte corruption,
// hand-built files with bad blocks (each error names the file, the block and the field), and the
// fuzzer's seed corpus. validate()'s rules one by one: model_io_validate_test.cpp.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>

#include "avateer/asm_core/model_io.h"
#include "avateer/data_schema/files.h"
#include "model_io_fixtures.h"
#include "testing.h"

namespace avateer::asm_core {
namespace {

namespace fs = std::filesystem;
using fixtures::doc_container;
using fixtures::make_model;
using fixtures::small_model;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::uint8_t> bytes_of(const schema::Container& c) { return schema::encode_container(c).value(); }
Result<AsmModel> decode(const schema::Container& c) { return decode_model(bytes_of(c), "bad.avtm"); }

schema::Block& block(schema::Container& c, std::string_view name) {
  for (schema::Block& b : c.blocks) {
    if (b.name == name) return b;
  }
  ADD_FAILURE() << "no block " << name;
  std::abort();
}

void set_u32(std::vector<std::uint8_t>& b, std::size_t offset, std::uint32_t v) { std::memcpy(b.data() + offset, &v, 4); }

// The error is of `kind`, from bad.avtm, for `field`, and its message says both (and `what_part`).
void expect_error(const Result<AsmModel>& r, ErrorKind kind, const std::string& field, const std::string& what_part = "") {
  ASSERT_FALSE(r.ok()) << "expected an error for " << field;
  const Error& e = r.error();
  EXPECT_EQ(e.kind(), kind) << e.message();
  EXPECT_EQ(e.source(), "bad.avtm") << e.message();
  EXPECT_EQ(e.field(), field) << e.message();
  EXPECT_NE(e.message().find("bad.avtm: " + field), std::string::npos) << e.message();
  if (!what_part.empty()) {
    EXPECT_NE(e.what().find(what_part), std::string::npos) << e.message();
  }
}

// ---- Round trips ----------------------------------------------------------------------------------

void expect_round_trip(const AsmModel& m) {
  ASSERT_TRUE(validate(m).ok()) << validate(m).error().message();
  auto bytes = encode_model(m);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message();
  auto back = decode_model(*bytes, "model.avtm");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_TRUE(*back == m);
  EXPECT_EQ(encode_model(m).value(), *bytes) << "the encoder is deterministic";
  EXPECT_EQ(encode_model(*back).value(), *bytes) << "decode, encode gives the same bytes";
}

TEST(AsmModelFile, RoundTrip68Landmarks) { expect_round_trip(make_model({.landmarks = 68, .modes = 12, .levels = 3, .seed = 11})); }

TEST(AsmModelFile, RoundTrip500LandmarksDense) {
  const AsmModel m = make_model({.landmarks = 500, .modes = 40, .levels = 3, .dense = true, .seed = 12});
  ASSERT_TRUE(m.template_link.has_value());
  expect_round_trip(m);
}

TEST(AsmModelFile, RoundTripEdgeCases) {
  AsmModel m = small_model();
  m.shape.eigenvectors.resize(12, 0);  // a rigid model: no modes
  m.shape.eigenvalues.resize(0);
  m.training_options_json = "";
  m.template_link.reset();
  m.box.dx = -0.0;
  expect_round_trip(m);
  m = make_model({.landmarks = 3, .modes = 6, .levels = 1, .patches = false});  // M = 2N
  expect_round_trip(m);
}

// The encoder writes exactly the blocks data-schema/docs/asm-model.md describes (the fixtures
// write them from the document, independently).
TEST(AsmModelFile, BlocksAreAsDocumented) {
  for (const AsmModel& m : {small_model(), make_model({.landmarks = 68, .modes = 5, .levels = 2, .seed = 5})}) {
    const auto c = schema::decode_container(encode_model(m).value(), "model.avtm");
    ASSERT_TRUE(c.ok());
    EXPECT_TRUE(*c == doc_container(m));
  }
}

// ---- Files --------------------------------------------------------------------------------------

TEST(AsmModelFile, WriteThenRead) {
  testing::ScratchDir dir;
  const AsmModel m = make_model({.landmarks = 68, .modes = 8, .levels = 3, .seed = 21});
  ASSERT_TRUE(write_model(dir / "face.avtm", m).ok());
  auto back = read_model(dir / "face.avtm");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_TRUE(*back == m);
  auto bytes = schema::read_file(dir / "face.avtm", kMaxModelFileBytes);
  ASSERT_TRUE(bytes.ok());
  const auto expected = encode_model(m).value();
  EXPECT_EQ(*bytes, std::string(expected.begin(), expected.end()));
}

TEST(AsmModelFile, InvalidModelIsNotWrittenAndTheOldFileStays) {
  testing::ScratchDir dir;
  const fs::path path = dir / "face.avtm";
  const AsmModel good = small_model();
  ASSERT_TRUE(write_model(path, good).ok());
  AsmModel bad = good;
  bad.landmarks.weights[2] = 0;
  const Status s = write_model(path, bad);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().kind(), ErrorKind::kInvalid);
  EXPECT_EQ(s.error().source(), path.string());
  EXPECT_EQ(s.error().field(), "landmarks.weights[2]");
  EXPECT_TRUE(read_model(path).value() == good);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1) << "no temporary file is left";
}

TEST(AsmModelFile, ReadFailuresNameTheFile) {
  testing::ScratchDir dir;
  auto missing = read_model(dir / "none.avtm");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind(), ErrorKind::kIo);
  EXPECT_NE(missing.error().message().find("none.avtm"), std::string::npos);
  std::ofstream(dir / "text.avtm") << "mean_shape 68\n";
  auto text = read_model(dir / "text.avtm");
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().kind(), ErrorKind::kParse);
  EXPECT_EQ(text.error().field(), "magic");
  EXPECT_NE(text.error().message().find("text.avtm"), std::string::npos);
}

// ---- Damaged bytes ------------------------------------------------------------------------------

TEST(AsmModelFile, EveryTruncationIsRejected) {
  const auto bytes = encode_model(small_model()).value();
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    auto r = decode_model(std::span(bytes).first(n), "cut.avtm");
    ASSERT_FALSE(r.ok()) << n << " of " << bytes.size() << " bytes accepted";
    EXPECT_EQ(r.error().source(), "cut.avtm");
    EXPECT_FALSE(r.error().field().empty()) << r.error().message();
    EXPECT_EQ(r.error().kind(), ErrorKind::kParse) << r.error().message();
  }
}

TEST(AsmModelFile, EverySingleByteCorruptionIsRejected) {
  const auto good = encode_model(small_model()).value();
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (const std::uint8_t flip : {0x01, 0x80, 0xFF}) {
      auto bytes = good;
      bytes[i] ^= flip;
      auto r = decode_model(bytes, "damaged.avtm");
      ASSERT_FALSE(r.ok()) << "byte " << i << " ^ " << int{flip} << " accepted";
      EXPECT_NE(r.error().message().find("damaged.avtm: "), std::string::npos);
    }
  }
}

// ---- Hand-built files with bad blocks -------------------------------------------------------------

struct BadModel {
  const char* name;
  std::function<void(AsmModel&)> change;
  std::string field;  // the error's field
  std::string what_part;
};

// Models that fail validate(), written with the documented layout: decode_model refuses each, and
// names the block holding the field.
TEST(AsmModelFile, SemanticErrorsNameTheBlockAndField) {
  const std::vector<BadModel> cases = {
      {"NaN in the mean", [](AsmModel& m) { m.shape.mean[3] = kNaN; }, "block \"mean_shape\": shape.mean[3]", "nan"},
      {"ascending eigenvalues", [](AsmModel& m) { m.shape.eigenvalues[1] = 10; }, "block \"eigen\": shape.eigenvalues[1]", "descending"},
      {"infinite eigenvalue", [](AsmModel& m) { m.shape.eigenvalues[2] = std::numeric_limits<double>::infinity(); },
       "block \"eigen\": shape.eigenvalues[2]", "finite"},
      {"zero clamp", [](AsmModel& m) { m.shape.clamp_sigmas = 0; }, "block \"eigen\": shape.clamp_sigmas", "> 0"},
      {"modes not orthonormal", [](AsmModel& m) { m.shape.eigenvectors.col(1) *= 2; }, "block \"eigen\": shape.eigenvectors", "orthonormal"},
      {"NaN in an inverse covariance",
       [](AsmModel& m) { m.levels[1].profiles[4].inv_covariance(0, 1) = m.levels[1].profiles[4].inv_covariance(1, 0) = kNaN; },
       "block \"profiles\": levels[1].profiles[4].inv_covariance", "(1, 0)"},
      {"1D profile of the wrong size",
       [](AsmModel& m) {
         m.levels[0].profiles[0].mean.resize(4);
         m.levels[0].profiles[0].inv_covariance = Eigen::MatrixXd::Identity(4, 4);
       },
       "block \"profiles\": levels[0].profiles[0].mean", "2k+1"},
      {"levels of fewer landmarks than the mean",
       [](AsmModel& m) {
         for (ProfileLevel& l : m.levels) {
           l.kinds.pop_back();
           l.profiles.pop_back();
         }
       },
       "block \"profiles\": levels[0].kinds", "expected N = 6"},
      {"unknown profile kind", [](AsmModel& m) { m.levels[0].kinds[0] = static_cast<ProfileKind>(7); }, "block \"profiles\": levels[0].kinds[0]",
       "value 7"},
      {"zero half length", [](AsmModel& m) { m.levels[0].half_length = 0; }, "block \"profiles\": levels[0].half_length", "1..1024"},
      {"negative training cost", [](AsmModel& m) { m.levels[1].train_cost_mean = -1; }, "block \"profiles\": levels[1].train_cost_mean", ">= 0"},
      {"zero face radius", [](AsmModel& m) { m.face_radius = 0; }, "block \"profiles\": face_radius", "> 0"},
      {"no levels", [](AsmModel& m) { m.levels.clear(); }, "block \"profiles\": levels", "0 levels"},
      {"mirror not an involution", [](AsmModel& m) { m.landmarks.mirror[0] = 1; }, "block \"landmarks\": landmarks.mirror[0]",
       "mirror[mirror[i]] == i"},
      {"mirror out of range", [](AsmModel& m) { m.landmarks.mirror[2] = 6; }, "block \"landmarks\": landmarks.mirror[2]", "0..5"},
      {"neighbour out of range", [](AsmModel& m) { m.landmarks.neighbours[0][1] = 99; }, "block \"landmarks\": landmarks.neighbours[0][1]", "99"},
      {"model normal not unit", [](AsmModel& m) { m.landmarks.model_normals.row(2) << 0.5, 0; }, "block \"landmarks\": landmarks.model_normals[2]",
       "unit"},
      {"negative weight", [](AsmModel& m) { m.landmarks.weights[4] = -1; }, "block \"landmarks\": landmarks.weights[4]", "> 0"},
      {"landmarks of another model", [](AsmModel& m) { m.landmarks = make_model({.landmarks = 5, .modes = 1, .levels = 1}).landmarks; },
       "block \"landmarks\": landmarks.mirror", "5 entries, expected N = 6"},
      {"NaN box scale", [](AsmModel& m) { m.box.scale = kNaN; }, "block \"box\": box.scale", "finite"},
      {"detector name with a newline", [](AsmModel& m) { m.box.detector = "haar\n"; }, "block \"box\": box.detector", "printable"},
      {"upper-case manifest hash", [](AsmModel& m) { m.template_link->manifest_sha256[0] = 'A'; },
       "block \"template\": template_link.manifest_sha256", "hex"},
      {"bad template id", [](AsmModel& m) { m.template_link->id = "-x"; }, "block \"template\": template_link.id", "not a valid id"},
      {"three ibug68 entries",
       [](AsmModel& m) {
         m.ibug68 = {0, 1, 2};
       },
       "block \"ibug68\": ibug68", "0 or 68"},
      {"training options not JSON", [](AsmModel& m) { m.training_options_json = R"({"a": })"; }, "block \"training_options\": training_options_json",
       "not JSON"},
      {"training options not UTF-8", [](AsmModel& m) { m.training_options_json = "\"\xff\""; }, "block \"training_options\": training_options_json",
       "UTF-8"},
  };
  for (const BadModel& c : cases) {
    SCOPED_TRACE(c.name);
    AsmModel m = small_model();
    c.change(m);
    expect_error(decode(doc_container(m)), ErrorKind::kInvalid, c.field, c.what_part);
    EXPECT_FALSE(encode_model(m).ok()) << "the encoder refuses it too";
  }
}

struct BadBytes {
  const char* name;
  std::function<void(schema::Container&)> change;
  ErrorKind kind;
  std::string field;
  std::string what_part;
};

// Structure the reader checks itself, before allocating: counts over their limits (kTooLarge) or
// over the bytes left (kParse), zero descriptor sizes, bytes after a block's last field.
TEST(AsmModelFile, StructuralErrorsNameTheBlockAndField) {
  // Offsets in the small model's blocks (data-schema/docs/asm-model.md).
  constexpr std::size_t kFirstProfileSize = 4 + 4 + 8 + 4 * 4 + 8 + 1;  // counts, face_radius, level fields, kind
  const std::vector<BadBytes> cases = {
      {"landmark count over the limit", [](schema::Container& c) { set_u32(block(c, "mean_shape").bytes, 0, 0xFFFFFFFFu); }, ErrorKind::kTooLarge,
       "block \"mean_shape\": landmark_count", "limit is 1000000"},
      {"landmark count over the bytes left", [](schema::Container& c) { set_u32(block(c, "mean_shape").bytes, 0, 900000); }, ErrorKind::kParse,
       "block \"mean_shape\": shape.mean", "truncated"},
      {"mode count over the limit", [](schema::Container& c) { set_u32(block(c, "eigen").bytes, 4, 3000000); }, ErrorKind::kTooLarge,
       "block \"eigen\": mode_count", "limit"},
      {"mode count over the bytes left", [](schema::Container& c) { set_u32(block(c, "eigen").bytes, 4, 1000000); }, ErrorKind::kParse,
       "block \"eigen\": shape.eigenvalues", "truncated"},
      {"eigenvectors over the bytes left", [](schema::Container& c) { set_u32(block(c, "eigen").bytes, 0, 1000000); }, ErrorKind::kParse,
       "block \"eigen\": shape.eigenvectors", "truncated"},
      {"17 levels", [](schema::Container& c) { set_u32(block(c, "profiles").bytes, 0, 17); }, ErrorKind::kTooLarge, "block \"profiles\": level_count",
       "limit is 16"},
      {"profile landmarks over the bytes left", [](schema::Container& c) { set_u32(block(c, "profiles").bytes, 4, 900000); }, ErrorKind::kParse,
       "block \"profiles\": levels[0].profiles", "truncated"},
      {"descriptor size over the limit", [&](schema::Container& c) { set_u32(block(c, "profiles").bytes, kFirstProfileSize, 5000); },
       ErrorKind::kTooLarge, "block \"profiles\": levels[0].profiles[0].size", "limit is 4096"},
      {"descriptor size over the bytes left", [&](schema::Container& c) { set_u32(block(c, "profiles").bytes, kFirstProfileSize, 4000); },
       ErrorKind::kParse, "block \"profiles\": levels[0].profiles[0].mean", "truncated"},
      {"empty descriptor", [&](schema::Container& c) { set_u32(block(c, "profiles").bytes, kFirstProfileSize, 0); }, ErrorKind::kInvalid,
       "block \"profiles\": levels[0].profiles[0].size", "1..4096"},
      {"landmark info over the bytes left", [](schema::Container& c) { set_u32(block(c, "landmarks").bytes, 0, 900000); }, ErrorKind::kParse,
       "block \"landmarks\": landmarks", "truncated"},
      {"detector name over the limit", [](schema::Container& c) { set_u32(block(c, "box").bytes, 0, 0xFFFFFFFFu); }, ErrorKind::kTooLarge,
       "block \"box\": box.detector", "limit is 256"},
      {"training options over the limit", [](schema::Container& c) { set_u32(block(c, "training_options").bytes, 0, 1u << 21); },
       ErrorKind::kTooLarge, "block \"training_options\": training_options_json", "limit"},
      {"ibug68 count over the limit", [](schema::Container& c) { set_u32(block(c, "ibug68").bytes, 0, 1000); }, ErrorKind::kTooLarge,
       "block \"ibug68\": count", "limit is 68"},
      {"a byte after the box", [](schema::Container& c) { block(c, "box").bytes.push_back(0); }, ErrorKind::kInvalid, "block \"box\": end",
       "1 unexpected bytes"},
      {"a cut template block", [](schema::Container& c) { block(c, "template").bytes.resize(70); }, ErrorKind::kParse,
       "block \"template\": template_link.manifest_sha256", "truncated"},
      {"another format", [](schema::Container& c) { c.format = "avateer.pca"; }, ErrorKind::kVersion, "format", "expected \"avateer.asm\""},
      {"format version 3", [](schema::Container& c) { c.format_version = 3; }, ErrorKind::kVersion, "format_version",
       "reads versions 1 and 2, found 3"},
      {"version 2 without a cascade", [](schema::Container& c) { c.format_version = 2; }, ErrorKind::kInvalid, "block \"cascade\"", "missing"},
      {"format version 0", [](schema::Container& c) { c.format_version = 0; }, ErrorKind::kVersion, "format_version", "found 0"},
  };
  for (const BadBytes& bad : cases) {
    SCOPED_TRACE(bad.name);
    schema::Container c = doc_container(small_model());
    bad.change(c);
    expect_error(decode(c), bad.kind, bad.field, bad.what_part);
  }
}

TEST(AsmModelFile, CascadeBlockIsCheckedAndVersioned) {
  const AsmModel m = make_model({.landmarks = 6, .modes = 2, .levels = 0, .cascade = true, .seed = 9});
  // The documented layout decodes to the model, and the encoder writes exactly it.
  auto good = decode(doc_container(m));
  ASSERT_TRUE(good) << good.error().message();
  EXPECT_TRUE(*good == m);
  EXPECT_EQ(encode_model(m).value(), schema::encode_container(doc_container(m)).value());
  struct BadCascade {
    const char* name;
    std::function<void(schema::Container&)> change;
    ErrorKind kind;
    std::string field, what_part;
  };
  // Offsets in the cascade block: K (4), 3 indices (12), cells (4), bins (4), then S at 24 and the
  // first stage's radius at 28, patch at 36, rows at 44, cols at 48.
  const std::vector<BadCascade> cases = {
      {"a cascade in a version-1 file", [](schema::Container& c) { c.format_version = 1; }, ErrorKind::kInvalid, "block \"cascade\"", "version-1"},
      {"33 stages", [](schema::Container& c) { set_u32(block(c, "cascade").bytes, 24, 33); }, ErrorKind::kTooLarge,
       "block \"cascade\": cascade.stage_count", "limit is 32"},
      {"a regressor over the bytes left", [](schema::Container& c) { set_u32(block(c, "cascade").bytes, 44, 1000000); }, ErrorKind::kParse,
       "block \"cascade\": cascade.stages[0].regressor", "truncated"},
      {"feature landmarks over the bytes left", [](schema::Container& c) { set_u32(block(c, "cascade").bytes, 0, 900000); }, ErrorKind::kParse,
       "block \"cascade\": cascade.feature_landmarks", "truncated"},
      {"a landmark out of range", [](schema::Container& c) { set_u32(block(c, "cascade").bytes, 4, 77); }, ErrorKind::kInvalid,
       "block \"cascade\": cascade.feature_landmarks[0]", "expected 0..5"},
      {"a byte after the cascade", [](schema::Container& c) { block(c, "cascade").bytes.push_back(0); }, ErrorKind::kInvalid,
       "block \"cascade\": end", "unexpected"},
  };
  for (const BadCascade& bad : cases) {
    SCOPED_TRACE(bad.name);
    schema::Container c = doc_container(m);
    bad.change(c);
    expect_error(decode(c), bad.kind, bad.field, bad.what_part);
  }
  // A stage whose frame is too large for its mean, and a regressor of the wrong shape.
  AsmModel big = m;
  big.cascade->stages[0].frame_radius = 256;
  big.shape.mean *= 1.0;
  big.cascade->stages[0].patch_half = 4;
  if (frame_half_side(big.shape, big.cascade->stages[0]) > kMaxFrameHalfSide) {
    EXPECT_EQ(validate(big).error().kind(), ErrorKind::kTooLarge);
  }
  AsmModel wrong = m;
  wrong.cascade->stages[1].regressor.conservativeResize(Eigen::NoChange, wrong.cascade->stages[1].regressor.cols() + 1);
  ASSERT_FALSE(validate(wrong).ok());
  EXPECT_NE(validate(wrong).error().field().find("cascade.stages[1].regressor"), std::string::npos);
}

TEST(AsmModelFile, EveryRequiredBlockIsRequired) {
  for (const char* name : {"mean_shape", "eigen", "profiles", "landmarks", "box", "ibug68", "training_options"}) {
    SCOPED_TRACE(name);
    schema::Container c = doc_container(small_model());
    std::erase_if(c.blocks, [&](const schema::Block& b) { return b.name == name; });
    expect_error(decode(c), ErrorKind::kInvalid, "block \"" + std::string(name) + "\"", "missing");
  }
}

TEST(AsmModelFile, TemplateBlockIsOptionalAndUnknownBlocksAreIgnored) {
  AsmModel m = small_model();
  schema::Container c = doc_container(m);
  std::erase_if(c.blocks, [](const schema::Block& b) { return b.name == "template"; });
  m.template_link.reset();
  auto back = decode(c);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_TRUE(*back == m);
  c.blocks.insert(c.blocks.begin(), {"notes.v2", {1, 2, 3}});  // from a later writer
  std::swap(c.blocks[1], c.blocks[3]);                         // block order does not matter
  back = decode(c);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_TRUE(*back == m);
}

// ---- The fuzzer's seed corpus ---------------------------------------------------------------------

// The fuzzer's second input form (fuzz_asm_model.cpp): blocks without a container, each
// u8 name index, u32 length, payload; the fuzzer wraps them in a container with good checksums.
std::vector<std::uint8_t> as_block_list(const schema::Container& c) {
  const std::vector<std::string> names = {"mean_shape", "eigen",  "profiles",         "landmarks", "box",
                                          "template",   "ibug68", "training_options", "extra",     "cascade"};
  schema::ByteWriter w;
  for (const schema::Block& b : c.blocks) {
    w.u8(static_cast<std::uint8_t>(std::find(names.begin(), names.end(), b.name) - names.begin()));
    w.u32(static_cast<std::uint32_t>(b.bytes.size()));
    for (const std::uint8_t v : b.bytes) w.u8(v);
  }
  return w.take();
}

// Writes the seed corpus when AVATEER_WRITE_SEED_CORPUS=1 (then commit fuzz/corpus/asm_model/);
// otherwise checks the committed files: the models decode and re-encode to the same bytes, the
// truncated one is refused.
TEST(AsmModelFile, SeedCorpus) {
  const fs::path dir = testing::source_root() / "fuzz" / "corpus" / "asm_model";
  const AsmModel tiny = make_model({.landmarks = 4, .modes = 2, .levels = 1, .patches = false, .seed = 31});
  const AsmModel two_levels = make_model({.landmarks = 5, .modes = 4, .levels = 2, .patches = false, .seed = 32});
  const AsmModel mixed = make_model({.landmarks = 6, .modes = 3, .levels = 1, .dense = true, .seed = 33});
  const AsmModel cascade = make_model({.landmarks = 5, .modes = 2, .levels = 0, .cascade = true, .seed = 34});
  const auto mixed_bytes = encode_model(mixed).value();
  const std::vector<std::pair<std::string, std::vector<std::uint8_t>>> files = {
      {"tiny_1d.avtm", encode_model(tiny).value()},
      {"two_levels_1d.avtm", encode_model(two_levels).value()},
      {"mixed_dense.avtm", mixed_bytes},
      {"truncated.avtm",
       std::vector<std::uint8_t>(mixed_bytes.begin(), mixed_bytes.begin() + static_cast<std::ptrdiff_t>(mixed_bytes.size() * 3 / 5))},
      {"tiny_1d.blocks", as_block_list(doc_container(tiny))},
      {"mixed_dense.blocks", as_block_list(doc_container(mixed))},
      {"cascade.avtm", encode_model(cascade).value()},
      {"cascade.blocks", as_block_list(doc_container(cascade))},
  };
  if (const char* w = std::getenv("AVATEER_WRITE_SEED_CORPUS"); w && std::string(w) == "1") {
    fs::create_directories(dir);
    for (const auto& [name, bytes] : files) {
      ASSERT_TRUE(schema::write_file_atomic(dir / name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size())).ok());
    }
    return;
  }
  for (const auto& [name, expected] : files) {
    if (!name.ends_with(".avtm")) continue;
    SCOPED_TRACE(name);
    auto m = read_model(dir / name);
    if (name == "truncated.avtm") {
      ASSERT_FALSE(m.ok());
      EXPECT_EQ(m.error().kind(), ErrorKind::kParse);
      continue;
    }
    ASSERT_TRUE(m.ok()) << m.error().message() << " (regenerate: AVATEER_WRITE_SEED_CORPUS=1)";
    auto bytes = schema::read_file(dir / name, kMaxModelFileBytes).value();
    const auto again = encode_model(*m).value();
    EXPECT_EQ(std::string(again.begin(), again.end()), bytes);
    EXPECT_LT(bytes.size(), 8000u) << "seed files stay small";
  }
}

}  // namespace
}  // namespace avateer::asm_core
