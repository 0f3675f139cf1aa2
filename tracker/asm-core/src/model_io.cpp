// The "avateer.asm" blocks: encode_model / decode_model and the file functions. The byte layout is
// data-schema/docs/asm-model.md; the rules a decoded model must pass are validate()'s
// (model_io_validate.cpp). Decoding here checks only structure (counts against limits and against
// the bytes left, before allocating; every block read to its end); validate() does the rest.
#include <bit>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/asm_core/model_io.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/model_container.h"

namespace avateer::asm_core {
namespace {

static_assert(std::endian::native == std::endian::little, "the model file code assumes a little-endian host");
static_assert(sizeof(int) == 4, "landmark indices are stored as 32-bit integers");

using schema::ByteReader;
using schema::ByteWriter;

// The block names, in the order encode_model writes them.
constexpr std::string_view kMeanShape = "mean_shape";
constexpr std::string_view kEigen = "eigen";
constexpr std::string_view kProfiles = "profiles";
constexpr std::string_view kLandmarks = "landmarks";
constexpr std::string_view kBox = "box";
constexpr std::string_view kTemplate = "template";
constexpr std::string_view kIbug68 = "ibug68";
constexpr std::string_view kTrainingOptions = "training_options";
constexpr std::string_view kCascade = "cascade";  // version 2

constexpr std::size_t kMaxTemplateIdBytes = 64;  // names.h id rule
constexpr std::size_t kSha256HexBytes = 64;
// The fewest bytes one landmark's profile takes in the profiles block: kind, D, and D = 1.
constexpr std::uint64_t kMinProfileBytes = 1 + 4 + 8 + 8;
// The bytes one landmark takes in the landmarks block: mirror, neighbours, normal, weight.
constexpr std::uint64_t kLandmarkBytes = 4 + 2 * 4 + 2 * 8 + 8;

std::string block_label(std::string_view block) { return "block \"" + std::string(block) + "\""; }

// The block holding a model field named by validate().
std::string_view block_of(const std::string& field) {
  const auto starts = [&](std::string_view p) { return field.rfind(p, 0) == 0; };
  if (starts("shape.mean")) return kMeanShape;
  if (starts("shape.")) return kEigen;
  if (starts("levels") || starts("face_radius")) return kProfiles;
  if (starts("landmarks")) return kLandmarks;
  if (starts("box")) return kBox;
  if (starts("template_link")) return kTemplate;
  if (starts("ibug68")) return kIbug68;
  if (starts("cascade")) return kCascade;
  return kTrainingOptions;
}

// ---- Writing ------------------------------------------------------------------------------------

void put_doubles(ByteWriter& w, const double* v, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) w.f64(v[i]);
}
void put_i32(ByteWriter& w, int v) { w.u32(static_cast<std::uint32_t>(v)); }
void put_count(ByteWriter& w, std::size_t n) { w.u32(static_cast<std::uint32_t>(n)); }

std::vector<std::uint8_t> mean_shape_block(const ShapeModel& s) {
  ByteWriter w;
  put_count(w, static_cast<std::size_t>(s.landmark_count()));
  put_doubles(w, s.mean.data(), s.mean.size());
  return w.take();
}

std::vector<std::uint8_t> eigen_block(const ShapeModel& s) {
  ByteWriter w;
  put_count(w, static_cast<std::size_t>(s.landmark_count()));
  put_count(w, static_cast<std::size_t>(s.mode_count()));
  w.f64(s.clamp_sigmas);
  put_doubles(w, s.eigenvalues.data(), s.eigenvalues.size());
  put_doubles(w, s.eigenvectors.data(), s.eigenvectors.size());  // column-major: mode by mode
  return w.take();
}

std::vector<std::uint8_t> profiles_block(const AsmModel& m) {
  ByteWriter w;
  put_count(w, m.levels.size());
  put_count(w, static_cast<std::size_t>(m.landmark_count()));
  w.f64(m.face_radius);
  for (const ProfileLevel& level : m.levels) {
    put_i32(w, level.half_length);
    put_i32(w, level.search_half_range);
    put_i32(w, level.patch_half_size);
    put_i32(w, level.patch_search_half_range);
    w.f64(level.train_cost_mean);
    for (std::size_t i = 0; i < level.profiles.size(); ++i) {
      const ProfileModel& p = level.profiles[i];
      w.u8(static_cast<std::uint8_t>(level.kinds[i]));
      put_count(w, static_cast<std::size_t>(p.mean.size()));
      put_doubles(w, p.mean.data(), p.mean.size());
      for (Eigen::Index r = 0; r < p.inv_covariance.rows(); ++r) {  // upper triangle, row by row
        for (Eigen::Index c = r; c < p.inv_covariance.cols(); ++c) w.f64(p.inv_covariance(r, c));
      }
    }
  }
  return w.take();
}

std::vector<std::uint8_t> landmarks_block(const LandmarkInfo& lm) {
  ByteWriter w;
  put_count(w, lm.mirror.size());
  for (const int v : lm.mirror) put_i32(w, v);
  for (const auto& [prev, next] : lm.neighbours) {
    put_i32(w, prev);
    put_i32(w, next);
  }
  for (Eigen::Index i = 0; i < lm.model_normals.rows(); ++i) {
    w.f64(lm.model_normals(i, 0));
    w.f64(lm.model_normals(i, 1));
  }
  put_doubles(w, lm.weights.data(), lm.weights.size());
  return w.take();
}

std::vector<std::uint8_t> box_block(const BoxPlacement& b) {
  ByteWriter w;
  w.string(b.detector);
  w.f64(b.dx);
  w.f64(b.dy);
  w.f64(b.scale);
  return w.take();
}

std::vector<std::uint8_t> template_block(const TemplateLink& t) {
  ByteWriter w;
  w.string(t.id);
  w.string(t.manifest_sha256);
  return w.take();
}

std::vector<std::uint8_t> ibug68_block(const std::vector<int>& ibug68) {
  ByteWriter w;
  put_count(w, ibug68.size());
  for (const int v : ibug68) put_i32(w, v);
  return w.take();
}

std::vector<std::uint8_t> cascade_block(const RegressionCascade& c) {
  ByteWriter w;
  put_count(w, c.feature_landmarks.size());
  for (const int v : c.feature_landmarks) put_i32(w, v);
  put_i32(w, c.hat.cells);
  put_i32(w, c.hat.bins);
  put_count(w, c.stages.size());
  for (const CascadeStage& st : c.stages) {
    w.f64(st.frame_radius);
    w.f64(st.patch_half);
    put_count(w, static_cast<std::size_t>(st.regressor.rows()));
    put_count(w, static_cast<std::size_t>(st.regressor.cols()));
    for (Eigen::Index i = 0; i < st.regressor.size(); ++i) w.f32(st.regressor.data()[i]);  // column-major
  }
  put_count(w, static_cast<std::size_t>(c.quality_weights.size()));
  for (Eigen::Index i = 0; i < c.quality_weights.size(); ++i) w.f32(c.quality_weights[i]);
  w.f64(c.quality_threshold);
  return w.take();
}

std::vector<std::uint8_t> training_options_block(const std::string& json) {
  ByteWriter w;
  w.string(json);
  return w.take();
}

// ---- Reading ------------------------------------------------------------------------------------

// One block's payload: ByteReader with the block's name on every field, the "truncated: "
// wording, and reads of n values that check the bytes left before allocating.
class BlockIn {
 public:
  BlockIn(const schema::Block& b, const std::string& source) : r_(b.bytes, source), source_(source), label_(block_label(b.name)) {}

  std::string field(const std::string& f) const { return label_ + ": " + f; }

  Error error(ErrorKind kind, const std::string& f, const std::string& what) const { return Error(kind, source_, field(f), what); }
  Error truncated(const Error& e) const { return Error(ErrorKind::kParse, source_, e.field(), "truncated: " + e.what()); }

  // A u32 count in 0..max (kTooLarge above).
  Result<std::size_t> count(const std::string& f, std::size_t max) {
    auto v = r_.u32(field(f));
    if (!v) return truncated(v.error());
    if (*v > max) return error(ErrorKind::kTooLarge, f, std::to_string(*v) + ", the limit is " + std::to_string(max));
    return static_cast<std::size_t>(*v);
  }
  Result<int> i32(const std::string& f) {
    auto v = r_.u32(field(f));
    if (!v) return truncated(v.error());
    return static_cast<int>(static_cast<std::int32_t>(*v));
  }
  Result<double> f64(const std::string& f) {
    auto v = r_.f64(field(f));
    if (!v) return truncated(v.error());
    return *v;
  }
  Result<std::string> string(const std::string& f, std::size_t max_len) {
    auto v = r_.string(field(f), max_len);
    if (!v && v.error().kind() == ErrorKind::kParse) return truncated(v.error());
    return v;
  }
  Result<std::uint8_t> u8(const std::string& f) {
    auto v = r_.u8(field(f));
    if (!v) return truncated(v.error());
    return *v;
  }

  // Fails (kParse) unless `count` items of `item_bytes` each are left. Call before allocating.
  Status need(std::uint64_t count, std::uint64_t item_bytes, const std::string& f) const {
    // count < 2^43 (at most 2 N M) and item_bytes <= 36 in every call: the product cannot overflow.
    if (count * item_bytes > r_.remaining()) {
      return error(ErrorKind::kParse, f,
                   "truncated: " + std::to_string(count) + " values need " + std::to_string(count * item_bytes) + " bytes, " +
                       std::to_string(r_.remaining()) + " remain");
    }
    return Ok{};
  }
  // n raw little-endian values of type T into out (n * sizeof(T) bytes), after need().
  template <class T>
  Status raw(T* out, std::size_t n, const std::string& f) {
    auto b = r_.bytes(n * sizeof(T), field(f));
    if (!b) return truncated(b.error());
    if (n > 0) std::memcpy(out, b->data(), b->size());
    return Ok{};
  }
  Result<Eigen::VectorXd> doubles(std::size_t n, const std::string& f) {
    if (auto s = need(n, 8, f); !s) return s.error();
    Eigen::VectorXd v(static_cast<Eigen::Index>(n));
    if (auto s = raw(v.data(), n, f); !s) return s.error();
    return v;
  }
  Result<std::vector<int>> ints(std::size_t n, const std::string& f) {
    if (auto s = need(n, 4, f); !s) return s.error();
    std::vector<int> v(n);
    if (auto s = raw(v.data(), n, f); !s) return s.error();
    return v;
  }

  Status finish() const {
    if (r_.remaining() != 0)
      return error(ErrorKind::kInvalid, "end", std::to_string(r_.remaining()) + " unexpected bytes after the block's last field");
    return Ok{};
  }

 private:
  ByteReader r_;
  std::string source_;
  std::string label_;
};

// Unwraps a Result into `var`, returning its error from the enclosing function.
#define AVATEER_TRY(var, expr)                    \
  auto var##_result = (expr);                     \
  if (!var##_result) return var##_result.error(); \
  auto var = std::move(var##_result).value()

Status read_mean_shape(BlockIn in, ShapeModel& s) {
  AVATEER_TRY(n, in.count("landmark_count", static_cast<std::size_t>(kMaxLandmarks)));
  AVATEER_TRY(mean, in.doubles(2 * n, "shape.mean"));
  s.mean = std::move(mean);
  return in.finish();
}

Status read_eigen(BlockIn in, ShapeModel& s) {
  AVATEER_TRY(n, in.count("landmark_count", static_cast<std::size_t>(kMaxLandmarks)));
  AVATEER_TRY(m, in.count("mode_count", 2 * static_cast<std::size_t>(kMaxLandmarks)));
  AVATEER_TRY(clamp, in.f64("shape.clamp_sigmas"));
  AVATEER_TRY(values, in.doubles(m, "shape.eigenvalues"));
  const std::uint64_t cells = std::uint64_t{2} * n * m;  // <= 2^21 * 2^21
  if (auto st = in.need(cells, 8, "shape.eigenvectors"); !st) return st;
  Eigen::MatrixXd vectors(static_cast<Eigen::Index>(2 * n), static_cast<Eigen::Index>(m));
  if (auto st = in.raw(vectors.data(), static_cast<std::size_t>(cells), "shape.eigenvectors"); !st) return st;
  s.clamp_sigmas = clamp;
  s.eigenvalues = std::move(values);
  s.eigenvectors = std::move(vectors);
  return in.finish();
}

Status read_profile(BlockIn& in, ProfileLevel& level, const std::string& f) {
  AVATEER_TRY(kind, in.u8(f + ".kind"));
  AVATEER_TRY(d, in.count(f + ".size", static_cast<std::size_t>(kMaxDescriptorSize)));
  if (d == 0) return in.error(ErrorKind::kInvalid, f + ".size", "0, expected D in 1.." + std::to_string(kMaxDescriptorSize));
  ProfileModel p;
  AVATEER_TRY(mean, in.doubles(d, f + ".mean"));
  p.mean = std::move(mean);
  const std::uint64_t triangle = std::uint64_t{d} * (d + 1) / 2;
  if (auto st = in.need(triangle, 8, f + ".inv_covariance"); !st) return st;
  std::vector<double> upper(static_cast<std::size_t>(triangle));
  if (auto st = in.raw(upper.data(), upper.size(), f + ".inv_covariance"); !st) return st;
  const auto dd = static_cast<Eigen::Index>(d);
  p.inv_covariance.resize(dd, dd);
  std::size_t k = 0;
  for (Eigen::Index r = 0; r < dd; ++r) {
    for (Eigen::Index c = r; c < dd; ++c, ++k) {
      p.inv_covariance(r, c) = upper[k];
      p.inv_covariance(c, r) = upper[k];
    }
  }
  level.kinds.push_back(static_cast<ProfileKind>(kind));
  level.profiles.push_back(std::move(p));
  return Ok{};
}

Status read_profiles(BlockIn in, std::vector<ProfileLevel>& levels, double& face_radius) {
  AVATEER_TRY(count, in.count("level_count", static_cast<std::size_t>(kMaxLevels)));
  AVATEER_TRY(n, in.count("landmark_count", static_cast<std::size_t>(kMaxLandmarks)));
  AVATEER_TRY(radius, in.f64("face_radius"));
  face_radius = radius;
  for (std::size_t l = 0; l < count; ++l) {
    const std::string f = "levels[" + std::to_string(l) + "]";
    ProfileLevel level;
    AVATEER_TRY(half_length, in.i32(f + ".half_length"));
    AVATEER_TRY(range, in.i32(f + ".search_half_range"));
    AVATEER_TRY(patch_half_size, in.i32(f + ".patch_half_size"));
    AVATEER_TRY(patch_range, in.i32(f + ".patch_search_half_range"));
    AVATEER_TRY(cost, in.f64(f + ".train_cost_mean"));
    level.half_length = half_length;
    level.search_half_range = range;
    level.patch_half_size = patch_half_size;
    level.patch_search_half_range = patch_range;
    level.train_cost_mean = cost;
    if (auto st = in.need(n, kMinProfileBytes, f + ".profiles"); !st) return st;
    level.kinds.reserve(n);
    level.profiles.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (auto st = read_profile(in, level, f + ".profiles[" + std::to_string(i) + "]"); !st) return st;
    }
    levels.push_back(std::move(level));
  }
  return in.finish();
}

Status read_landmarks(BlockIn in, LandmarkInfo& lm) {
  AVATEER_TRY(n, in.count("landmark_count", static_cast<std::size_t>(kMaxLandmarks)));
  if (auto st = in.need(n, kLandmarkBytes, "landmarks"); !st) return st;
  AVATEER_TRY(mirror, in.ints(n, "landmarks.mirror"));
  AVATEER_TRY(neighbours, in.ints(2 * n, "landmarks.neighbours"));
  AVATEER_TRY(normals, in.doubles(2 * n, "landmarks.model_normals"));
  AVATEER_TRY(weights, in.doubles(n, "landmarks.weights"));
  lm.mirror = std::move(mirror);
  lm.neighbours.resize(n);
  for (std::size_t i = 0; i < n; ++i) lm.neighbours[i] = {neighbours[2 * i], neighbours[2 * i + 1]};
  lm.model_normals = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(normals.data(), static_cast<Eigen::Index>(n), 2);
  lm.weights = std::move(weights);
  return in.finish();
}

Status read_box(BlockIn in, BoxPlacement& b) {
  AVATEER_TRY(detector, in.string("box.detector", kMaxDetectorNameBytes));
  AVATEER_TRY(dx, in.f64("box.dx"));
  AVATEER_TRY(dy, in.f64("box.dy"));
  AVATEER_TRY(scale, in.f64("box.scale"));
  b = BoxPlacement{std::move(detector), dx, dy, scale};
  return in.finish();
}

Status read_template(BlockIn in, std::optional<TemplateLink>& t) {
  AVATEER_TRY(id, in.string("template_link.id", kMaxTemplateIdBytes));
  AVATEER_TRY(sha, in.string("template_link.manifest_sha256", kSha256HexBytes));
  t = TemplateLink{std::move(id), std::move(sha)};
  return in.finish();
}

Status read_ibug68(BlockIn in, std::vector<int>& ibug68) {
  AVATEER_TRY(n, in.count("count", 68));
  AVATEER_TRY(v, in.ints(n, "ibug68"));
  ibug68 = std::move(v);
  return in.finish();
}

Status read_cascade(BlockIn in, std::optional<RegressionCascade>& out) {
  RegressionCascade c;
  AVATEER_TRY(k, in.count("cascade.feature_landmark_count", static_cast<std::size_t>(kMaxLandmarks)));
  AVATEER_TRY(features, in.ints(k, "cascade.feature_landmarks"));
  c.feature_landmarks = std::move(features);
  AVATEER_TRY(cells, in.i32("cascade.hat.cells"));
  AVATEER_TRY(bins, in.i32("cascade.hat.bins"));
  c.hat = HatLayout{cells, bins};
  AVATEER_TRY(stages, in.count("cascade.stage_count", static_cast<std::size_t>(kMaxCascadeStages)));
  for (std::size_t i = 0; i < stages; ++i) {
    const std::string f = "cascade.stages[" + std::to_string(i) + "]";
    CascadeStage st;
    AVATEER_TRY(radius, in.f64(f + ".frame_radius"));
    AVATEER_TRY(patch, in.f64(f + ".patch_half"));
    AVATEER_TRY(rows, in.count(f + ".regressor.rows", kMaxRegressorRows));
    AVATEER_TRY(cols, in.count(f + ".regressor.cols", 4 + 2 * static_cast<std::size_t>(kMaxLandmarks)));
    const std::uint64_t cells_count = std::uint64_t{rows} * cols;  // < 2^24 * 2^22
    if (auto st2 = in.need(cells_count, 4, f + ".regressor"); !st2) return st2;
    st.frame_radius = radius;
    st.patch_half = patch;
    st.regressor.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    if (auto st2 = in.raw(st.regressor.data(), static_cast<std::size_t>(cells_count), f + ".regressor"); !st2) return st2;
    c.stages.push_back(std::move(st));
  }
  AVATEER_TRY(q, in.count("cascade.quality_weights.size", kMaxRegressorRows));
  if (auto st2 = in.need(q, 4, "cascade.quality_weights"); !st2) return st2;
  c.quality_weights.resize(static_cast<Eigen::Index>(q));
  if (auto st2 = in.raw(c.quality_weights.data(), q, "cascade.quality_weights"); !st2) return st2;
  AVATEER_TRY(threshold, in.f64("cascade.quality_threshold"));
  c.quality_threshold = threshold;
  out = std::move(c);
  return in.finish();
}

Status read_training_options(BlockIn in, std::string& json) {
  AVATEER_TRY(text, in.string("training_options_json", kMaxTrainingOptionsBytes));
  json = std::move(text);
  return in.finish();
}

#undef AVATEER_TRY

}  // namespace

Result<std::vector<std::uint8_t>> encode_model(const AsmModel& model) {
  if (auto s = validate(model); !s) return s.error();
  schema::Container c{std::string(kModelFormat), model.cascade ? kModelFormatVersion : kProfileModelFormatVersion, {}};
  const auto add = [&c](std::string_view name, std::vector<std::uint8_t> bytes) { c.blocks.push_back({std::string(name), std::move(bytes)}); };
  add(kMeanShape, mean_shape_block(model.shape));
  add(kEigen, eigen_block(model.shape));
  add(kProfiles, profiles_block(model));
  add(kLandmarks, landmarks_block(model.landmarks));
  add(kBox, box_block(model.box));
  if (model.template_link) add(kTemplate, template_block(*model.template_link));
  add(kIbug68, ibug68_block(model.ibug68));
  add(kTrainingOptions, training_options_block(model.training_options_json));
  if (model.cascade) add(kCascade, cascade_block(*model.cascade));
  schema::ContainerLimits limits;
  limits.max_total_bytes = kMaxModelFileBytes;
  return schema::encode_container(c, limits);
}

Result<AsmModel> decode_model(std::span<const std::uint8_t> bytes, const std::string& source) {
  schema::ContainerLimits limits;
  limits.max_total_bytes = kMaxModelFileBytes;
  auto c = schema::decode_container(bytes, source, limits);
  if (!c) return c.error();
  if (c->format != kModelFormat) {
    return Error(ErrorKind::kVersion, source, "format", "\"" + c->format + "\", expected \"" + std::string(kModelFormat) + "\" (not an ASM model)");
  }
  if (c->format_version != kModelFormatVersion && c->format_version != kProfileModelFormatVersion) {
    return Error(ErrorKind::kVersion, source, "format_version",
                 "this build reads versions " + std::to_string(kProfileModelFormatVersion) + " and " + std::to_string(kModelFormatVersion) +
                     ", found " + std::to_string(c->format_version));
  }
  const auto required = [&](std::string_view name) -> Result<BlockIn> {
    const schema::Block* b = c->find(name);
    if (!b) return Error(ErrorKind::kInvalid, source, block_label(name), "missing: every " + std::string(kModelFormat) + " file has one");
    return BlockIn(*b, source);
  };
  AsmModel m;
  for (const std::string_view name : {kMeanShape, kEigen, kProfiles, kLandmarks, kBox, kIbug68, kTrainingOptions}) {
    auto in = required(name);
    if (!in) return in.error();
    Status s = name == kMeanShape   ? read_mean_shape(*in, m.shape)
               : name == kEigen     ? read_eigen(*in, m.shape)
               : name == kProfiles  ? read_profiles(*in, m.levels, m.face_radius)
               : name == kLandmarks ? read_landmarks(*in, m.landmarks)
               : name == kBox       ? read_box(*in, m.box)
               : name == kIbug68    ? read_ibug68(*in, m.ibug68)
                                    : read_training_options(*in, m.training_options_json);
    if (!s) return s.error();
  }
  if (const schema::Block* t = c->find(kTemplate)) {
    if (auto s = read_template(BlockIn(*t, source), m.template_link); !s) return s.error();
  }
  const schema::Block* cascade = c->find(kCascade);
  if (cascade && c->format_version < kModelFormatVersion) {
    return Error(ErrorKind::kInvalid, source, block_label(kCascade), "a version-1 file cannot hold a cascade (version 2 does)");
  }
  if (!cascade && c->format_version == kModelFormatVersion) {
    return Error(ErrorKind::kInvalid, source, block_label(kCascade), "missing: every version-2 file has one");
  }
  if (cascade) {
    if (auto s = read_cascade(BlockIn(*cascade, source), m.cascade); !s) return s.error();
  }
  if (auto s = validate(m); !s) {
    const Error& e = s.error();
    return Error(e.kind(), source, block_label(block_of(e.field())) + ": " + e.field(), e.what());
  }
  return m;
}

Status write_model(const std::filesystem::path& path, const AsmModel& model) {
  auto bytes = encode_model(model);
  if (!bytes) return bytes.error().with_source(path.string());
  return schema::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()));
}

Result<AsmModel> read_model(const std::filesystem::path& path) {
  auto text = schema::read_file(path, kMaxModelFileBytes);
  if (!text) return text.error();
  return decode_model(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text->data()), text->size()), path.string());
}

}  // namespace avateer::asm_core
