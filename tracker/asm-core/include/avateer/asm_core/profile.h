// avateer/asm_core/profile.h — what the Active Shape Model sees of the image around a landmark:
// the grey pyramid, the direction a landmark is sampled along, and its descriptor. Training
// (trainer/profile_training.h) and search (search.h) both sample through this header only, so the
// two can never disagree.
//
// The pyramid (of the face region, below). Level 0 is the grey image (BGR, BGRA or grey input; 8-bit, 16-bit or float) as
// CV_32F; level l is cv::pyrDown of level l-1. A point p (level-0 pixels, 0-based centres) is at
// p / 2^l on level l (model.h), and one level pixel is 2^l image pixels.
//
// The direction of a landmark (landmark_directions):
// - kNormal1d with contour neighbours (prev, next) = LandmarkInfo::neighbours[i]: the unit normal
//   perpendicular to the tangent t = shape[next] - shape[prev], n = (-t.y, t.x) / |t|.
// - kNormal1d without neighbours (-1, -1): LandmarkInfo::model_normals row i rotated by the
//   rotation of the shape's pose (the similarity from the model frame to the image).
// - kPatch2d: the pose's unit x axis u = (cos theta, sin theta); the grid's second axis is
//   v = (-u.y, u.x). The patch turns with the face.
//
// The descriptors (Cootes et al. 1995 for the 1D profile):
// - kNormal1d, half length k: grey values are sampled (bilinear, border replicated) at
//   p + t n for t = -(k+1) .. k+1, their central differences d_t = (I_{t+1} - I_{t-1}) / 2 are
//   taken for t = -k .. k (2k+1 values, centred on the landmark), and the vector is divided by
//   the sum of its absolute values (plus kNormaliseEpsilon, so a flat region gives zeros).
// - kPatch2d, half size h: at the (2h+1)^2 grid points p + i u + j v (i, j = -h .. h, i fastest)
//   the central-difference gradient along u and along v (2 values per point, interleaved), the
//   whole 2 (2h+1)^2 vector divided by its sum of absolute values (plus kNormaliseEpsilon).
// A search samples once around the current point and reads every candidate from that: candidate
// offsets are o n (o = -r .. r) in 1D and ou u + ov v (ou, ov = -r .. r) in 2D, level pixels.
//
//   ProfileSampler sampler;                       // reusable scratch; reserve() once
//   sampler.sample(pyr.levels[l], ProfileKind::kNormal1d, level, p / 2^l, normal, r);
//   for (int c = 0; c < sampler.candidate_count(); ++c)
//     cost[c] = mahalanobis(level.profiles[i], sampler.descriptor(c), scratch);
//
// Failure: extract_face_region and build_pyramid fail (kInvalid) on an empty image, an unsupported channel count or
// depth, or fewer than 1 level. The sampler and the table functions do not fail; their
// preconditions (sizes as stated) are programmer errors.
// Thread safety: pure functions; a ProfileSampler is one thread's scratch.
// Tests: tests/tracker/asm_profile_test.cpp.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::asm_core {

// Added to the sum of absolute values when a descriptor is normalised: grey levels are 0..255,
// so this is far below any real edge and only keeps flat regions finite (all zeros).
inline constexpr double kNormaliseEpsilon = 1e-6;

// ---- The face region ---------------------------------------------------------------------------
//
// The ASM never samples the photo itself but the face's region: a square of side
// region_side(face_radius) pixels, centred on the face, in which the face's RMS radius is
// AsmModel::face_radius pixels. It is the grey image resampled by the similarity
// region = scale * image + offset (bilinear, border replicated); when scale < 1/2 the source is
// first halved with cv::pyrDown (as often as needed, at most kMaxRegionOctaves times) so that the
// resampling never skips pixels. Training extracts it around the true shape (centroid, RMS radius),
// search around the box's placed mean or the previous shape, so profiles are learned and searched
// at one face size, and the search's cost does not depend on the photo's resolution.

// Half the region's side in face radii: the face (about 1.5 radii from its centroid to the jaw)
// plus the coarsest level's search range.
inline constexpr double kRegionHalfSize = 3.0;
inline constexpr int kMaxRegionOctaves = 8;

// The side of the square region, pixels: 2 ceil(kRegionHalfSize * face_radius) + 1.
int region_side(double face_radius);

// region point = scale * image point + offset (both 0-based pixel centres).
struct FaceRegion {
  double scale = 1;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  Eigen::MatrixX2d to_region(const Eigen::MatrixX2d& image_shape) const;
  Eigen::MatrixX2d to_image(const Eigen::MatrixX2d& region_shape) const;
  numerics::Similarity2d as_similarity() const { return {scale, 0, offset}; }
};

// Scratch for extract_face_region: the grey image and its halvings. For frames of one size, no
// allocation after the first (beyond what OpenCV's own calls may do).
struct RegionScratch {
  cv::Mat grey;
  std::vector<cv::Mat> octaves;
};

// Writes into `region` (CV_8UC1, region_side(face_radius) square) the face region of `image`
// (grey, BGR or BGRA, 8-bit) for a face centred at `centre` (image pixels) of RMS radius `radius`
// (> 0, image pixels), and returns the mapping. Fails (kInvalid) on an empty or unsupported image
// or a non-positive or non-finite radius or centre.
Result<FaceRegion> extract_face_region(const cv::Mat& image, const Eigen::Vector2d& centre, double radius, double face_radius, RegionScratch& scratch,
                                       cv::Mat& region);

// ---- The pyramid -----------------------------------------------------------------------------

struct Pyramid {
  std::vector<cv::Mat> levels;  // CV_32FC1; levels[0] full size, levels[l] = pyrDown(levels[l-1])
  cv::Mat grey_scratch;         // rebuild_pyramid's 8/16-bit grey conversion, kept for reuse
  int level_count() const { return static_cast<int>(levels.size()); }
};

// 2^-level: multiply a level-0 point by this to get it on `level`.
double level_scale(int level);

Result<Pyramid> build_pyramid(const cv::Mat& image, int level_count);

// The same, reusing `pyramid`'s buffers when the image size is unchanged (io). OpenCV's own
// cvtColor / pyrDown may still allocate small row buffers internally.
Status rebuild_pyramid(const cv::Mat& image, int level_count, Pyramid& pyramid);

// Bilinear grey value at (x, y) of a CV_32FC1 image, 0-based pixel centres, border replicated.
double sample_bilinear(const cv::Mat& level_image, double x, double y);

// ---- Directions --------------------------------------------------------------------------------

// The sampling direction of every landmark (see the header comment) for `shape` (N x 2, any
// frame whose axes are the image's) whose pose (model frame -> that frame) is `pose`. Writes
// N x 2 unit vectors into `directions` (resized if needed). A degenerate tangent (prev and next
// coincide) falls back to the model normal rotated by the pose, or the pose's x axis.
void landmark_directions(const LandmarkInfo& landmarks, const std::vector<ProfileKind>& kinds, const Eigen::MatrixX2d& shape,
                         const numerics::Similarity2d& pose, Eigen::MatrixX2d& directions);

// ---- Descriptors -------------------------------------------------------------------------------

// D for a landmark of `kind` at `level`: 2k+1 (1D) or 2 (2h+1)^2 (2D).
int descriptor_size(ProfileKind kind, const ProfileLevel& level);

// Scratch for sampling one landmark's candidates. Sizes grow on demand; after reserve() with the
// largest sizes of a model, sample() does not allocate.
class ProfileSampler {
 public:
  // Makes room for every level of `levels` with candidate ranges up to their search ranges.
  void reserve(const std::vector<ProfileLevel>& levels);

  // Samples around `point` (level pixels) on `level_image` (a Pyramid level) along `direction`
  // (unit; the normal in 1D, the u axis in 2D) with candidate half range `range` (0: only the
  // point itself). Afterwards candidate_count() = 2 range + 1 (1D) or (2 range + 1)^2 (2D).
  void sample(const cv::Mat& level_image, ProfileKind kind, const ProfileLevel& level, const Eigen::Vector2d& point, const Eigen::Vector2d& direction,
              int range);

  int candidate_count() const { return candidate_count_; }
  // The normalised descriptor of candidate c (D values; valid until the next sample()).
  Eigen::Map<const Eigen::VectorXd> descriptor(int c) const;
  // Candidate c's offset from the point in the sampling axes: (o, 0) in 1D, (ou, ov) in 2D.
  Eigen::Vector2i offset(int c) const;
  // The same offset in level pixels of the image axes.
  Eigen::Vector2d image_offset(int c) const;

 private:
  ProfileKind kind_ = ProfileKind::kNormal1d;
  int range_ = 0, half_ = 0, size_ = 0, candidate_count_ = 0;
  Eigen::Vector2d u_ = Eigen::Vector2d::UnitX();
  std::vector<double> grey_;         // the sampled line or grid
  std::vector<double> gradient_;     // 1D: derivatives; 2D: (gu, gv) per grid point
  std::vector<double> descriptors_;  // candidate_count x D
};

// One descriptor: `sample(..., range = 0)` and candidate 0, as a vector (training and tests).
Eigen::VectorXd sample_descriptor(const cv::Mat& level_image, ProfileKind kind, const ProfileLevel& level, const Eigen::Vector2d& point,
                                  const Eigen::Vector2d& direction);

// (g - mean)^T inv_covariance (g - mean). `scratch` grows to 2D values when shorter (never shrinks).
double mahalanobis(const ProfileModel& model, const Eigen::Ref<const Eigen::VectorXd>& g, Eigen::VectorXd& scratch);

// ---- The iBUG 68-point scheme (300-W order, 0-based) -------------------------------------------

// Mirror partner of each point: jaw i <-> 16-i, brows 17..21 <-> 26..22, nose bridge 27..30 and
// 33, 51, 57, 62, 66 on the midline, nostrils 31 <-> 35, 32 <-> 34, eyes 36 <-> 45, 37 <-> 44,
// 38 <-> 43, 39 <-> 42, 40 <-> 47, 41 <-> 46, lips 48 <-> 54, 49 <-> 53, 50 <-> 52, 55 <-> 59,
// 56 <-> 58, 60 <-> 64, 61 <-> 63, 65 <-> 67. An involution.
std::vector<int> ibug68_mirror();

// (prev, next) of each point: the jaw 0..16, each brow, the nose bridge 27..30 and the nostrils
// 31..35 are open chains (an end point uses itself and its one neighbour); each eye (36..41,
// 42..47), the outer lips (48..59) and the inner lips (60..67) are closed loops.
std::vector<std::array<int, 2>> ibug68_neighbours();

// mirror, neighbours, zero model normals and unit weights for the 68 points.
LandmarkInfo ibug68_landmark_info();

}  // namespace avateer::asm_core
