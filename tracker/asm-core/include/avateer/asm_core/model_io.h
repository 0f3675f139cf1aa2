// avateer/asm_core/model_io.h — the ASM model file: checking an AsmModel, and reading and writing
// it as format "avateer.asm" (kModelFormat, version kModelFormatVersion) in the data-schema model
// container (data_schema/model_container.h).
//
// A model file is a container of eight named blocks, one per part of the model. Their byte layout,
// limits and versioning rules are in data-schema/docs/asm-model.md; in short:
//
//   block             holds                                                   required
//   mean_shape        N, the 2N mean shape values                             yes
//   eigen             2N x M eigenvectors, M eigenvalues, clamp_sigmas         yes
//   profiles          face_radius; per level its five parameters, then per
//                     landmark its kind, D, mean (D values), inverse
//                     covariance (the upper triangle of D x D)                 yes
//   landmarks         mirror, neighbours, model normals, weights               yes
//   box               detector name, dx, dy, scale                             yes
//   template          template id, manifest sha256                             only for dense models
//   ibug68            0 or 68 landmark indices                                 yes
//   training_options  the training options, JSON text                          yes
//   cascade           the regression cascade (cascade.h): feature landmarks,
//                     HAT layout, per stage its frame and regressor (float32),
//                     the off-face test's weights and threshold                 version 2 only
//
// Versions: a model with a cascade is written as version 2 (kModelFormatVersion), one without as
// version 1 (kProfileModelFormatVersion), byte for byte what earlier builds wrote. Both are read;
// a version-1 reader refuses version 2 files (kVersion) instead of misreading them.
//
// Reading is decode, then validate: a file is accepted only when the model it holds passes
// validate(), so a model that read_model() returns is always safe to search with. Writing
// validates first, and refuses an invalid model. Blocks this build does not know are ignored
// (forward compatibility: a later writer may add optional blocks without a version bump); a
// format name other than "avateer.asm", or a format version other than 1 or 2, is refused
// (kVersion).
//
//   Result<AsmModel> m = read_model("faces68.avtm");
//   if (!m) { std::cerr << m.error().message() << "\n"; return 1; }
//   // faces68.avtm: block "profiles": levels[2].profiles[17].inv_covariance: (3, 0) is nan, ...
//   Status s = write_model("copy.avtm", *m);
//
// Errors name the file (source; empty for encode_model and validate), the block, and the field in
// the model's own terms (`levels[2].profiles[17].inv_covariance`, `landmarks.mirror[5]`), and say
// what was expected and what was found. Kinds: kIo (file), kParse (not a container, truncated, a
// count larger than the bytes left), kChecksum (damaged bytes), kVersion (format or version),
// kTooLarge (a count over a limit below), kInvalid (a missing block, or a model that fails
// validate()).
//
// Hostile input: every count is checked against its limit and against the bytes left before
// anything is allocated, so memory use is bounded by a small multiple of the file's size, and the
// file's size by kMaxModelFileBytes.
//
// Determinism: encode_model writes the blocks in the order above with no timestamps or padding, so
// the same model always gives the same bytes, and decode_model(encode_model(m)) == m exactly.
//
// Thread safety: pure functions; concurrent calls are independent. Nothing is printed.
// Tests: tests/tracker/model_io_test.cpp, model_io_validate_test.cpp (unit); the fuzzer
// tests/tracker/fuzz_asm_model.cpp ("asm_model", seeds in fuzz/corpus/asm_model/).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"

namespace avateer::asm_core {

// ---- Limits (each also bounds what a hostile file can make the reader allocate) -----------------

// The largest model file: the container's own default limit.
inline constexpr std::size_t kMaxModelFileBytes = std::size_t{1} << 30;
// N: a dense model has one landmark per template vertex, and a template manifest allows 10^6.
inline constexpr int kMaxLandmarks = 1'000'000;
// Pyramid levels: 16 halvings shrink a 65536-pixel image to one pixel.
inline constexpr int kMaxLevels = 16;
// half_length / patch_half_size and search_half_range / patch_search_half_range, in level
// pixels: far beyond any useful profile, patch or search.
inline constexpr int kMaxProfileHalfLength = 1024;
inline constexpr int kMaxSearchHalfRange = 1024;
// D, the values in one descriptor: its inverse covariance is then at most 4096^2 doubles (128 MiB).
inline constexpr int kMaxDescriptorSize = 4096;
// BoxPlacement::detector: a cascade's name, not its content.
inline constexpr std::size_t kMaxDetectorNameBytes = 256;
// AsmModel::training_options_json: options, not data.
inline constexpr std::size_t kMaxTrainingOptionsBytes = std::size_t{1} << 20;
// Regression cascade (version 2): stages, and the rows of one regressor (K D + 1 values: K
// feature landmarks of D = cells^2 bins descriptor values; 2^24 floats a column).
inline constexpr std::size_t kMaxCascadeStages = 32;
inline constexpr std::size_t kMaxRegressorRows = std::size_t{1} << 24;
// HAT layout, and a stage's frame: its radius (pixels), its patch (mean radii) and its canvas
// (frame_half_side, pixels: a hostile mean shape cannot make a stage allocate a huge canvas).
inline constexpr int kMaxHatCells = 8;
inline constexpr int kMaxHatBins = 16;
inline constexpr double kMaxFrameRadius = 256;
inline constexpr double kMaxPatchHalf = 4;
inline constexpr int kMaxFrameHalfSide = 2048;
// JSON nesting depth accepted in training_options_json.
inline constexpr int kMaxTrainingOptionsDepth = 64;

// Tolerances of the rules below that hold only up to rounding.
inline constexpr double kOrthonormalTolerance = 1e-6;  // |P^T P - I|, per entry
inline constexpr double kMeanShapeTolerance = 1e-6;    // centroid and |RMS radius - 1|
inline constexpr double kUnitNormalTolerance = 1e-6;   // ||model normal| - 1|

// ---- Checking -----------------------------------------------------------------------------------

// Checks every rule of an AsmModel (N = mean.size() / 2 landmarks, M modes, D values in a
// descriptor), returning the first broken one (kInvalid, field named, e.g.
// `levels[2].profiles[17].inv_covariance`), or kTooLarge for a size over a limit above.
//
// Shape model (`shape.*`):
// - mean: 2N values, 2 <= N <= kMaxLandmarks (a similarity needs two points), finite, centred
//   (centroid within kMeanShapeTolerance of 0) and of unit RMS radius (within kMeanShapeTolerance).
// - eigenvectors: 2N x M, 0 <= M <= 2N, finite, orthonormal columns (within kOrthonormalTolerance).
// - eigenvalues: M values, finite, > 0, descending (each >= the next).
// - clamp_sigmas: finite, > 0.
// Profile models (`levels[l].*`):
// - 1 <= levels.size() <= kMaxLevels (0 allowed with a cascade).
// - 1 <= half_length, patch_half_size <= kMaxProfileHalfLength; 1 <= search_half_range,
//   patch_search_half_range <= kMaxSearchHalfRange; train_cost_mean finite, >= 0.
// - face_radius (stored with the profiles, which are learned at that face size): finite, > 0.
// - kinds: N entries, each kNormal1d or kPatch2d; profiles: N entries.
// - each profile: 1 <= D <= kMaxDescriptorSize, mean finite with D values, inv_covariance D x D,
//   finite, exactly symmetric (symmetrise with (A + A^T) / 2, which is exact), with a positive
//   diagonal (a necessary condition of positive definiteness; the full test costs D^3 and is the
//   trainer's to make).
// - D is the same for every landmark of one kind at one level (search samples one descriptor
//   size per kind), and for kNormal1d it is 2k+1 (the grey-level profile) or 2k (its
//   derivative), k = half_length. kPatch2d descriptors may have any D.
// Regression cascade (`cascade.*`, when set; then levels may be empty):
// - feature_landmarks: 1..N different indices in 0..N-1; hat: 1 <= cells <= kMaxHatCells,
//   2 <= bins <= kMaxHatBins; 1..kMaxCascadeStages stages.
// - each stage: frame_radius in (0, kMaxFrameRadius], patch_half in (0, kMaxPatchHalf], its canvas
//   at most kMaxFrameHalfSide (kTooLarge), regressor (K D + 1) x U (U = 4 + M, cascade.h),
//   finite.
// - quality_weights: empty or K D + 1 finite values; quality_threshold finite.
// Landmarks (`landmarks.*`):
// - mirror: N entries in 0..N-1, an involution (mirror[mirror[i]] == i).
// - neighbours: N pairs, each either (-1, -1) or two different indices in 0..N-1.
// - model_normals: N x 2, finite; a unit vector (within kUnitNormalTolerance) where neighbours is
//   (-1, -1), the zero vector elsewhere.
// - weights: N values, finite, > 0.
// The rest:
// - box: detector 1..kMaxDetectorNameBytes of printable ASCII; dx, dy finite; scale finite, > 0.
// - template_link, when set: id by the names.h id rule; manifest_sha256 64 lower-case hex digits.
// - ibug68: empty, or 68 different landmark indices in 0..N-1.
// - training_options_json: empty, or one JSON value (RFC 8259, valid UTF-8), at most
//   kMaxTrainingOptionsBytes long and kMaxTrainingOptionsDepth deep.
Status validate(const AsmModel& model);

// ---- Bytes --------------------------------------------------------------------------------------

// The model as the bytes of an "avateer.asm" container. Fails (kInvalid / kTooLarge, source empty)
// when validate(model) fails; the bytes depend only on the model.
Result<std::vector<std::uint8_t>> encode_model(const AsmModel& model);

// Parses a model file's bytes, then validates the model. `source` names the input in errors (a
// path, or a label such as "fuzz"). Fails as the header comment says; never aborts on any input.
Result<AsmModel> decode_model(std::span<const std::uint8_t> bytes, const std::string& source);

// ---- Files --------------------------------------------------------------------------------------

// Writes encode_model(model) to path atomically (schema::write_file_atomic: a temporary file in the
// same folder, then a rename), so a failed write leaves any previous file untouched. Fails with
// encode_model's errors (source = path) or kIo.
Status write_model(const std::filesystem::path& path, const AsmModel& model);

// Reads and decodes a model file (at most kMaxModelFileBytes). Fails with kIo, kTooLarge, or
// decode_model's errors with source = path.
Result<AsmModel> read_model(const std::filesystem::path& path);

}  // namespace avateer::asm_core
