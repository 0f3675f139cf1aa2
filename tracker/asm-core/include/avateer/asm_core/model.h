// avateer/asm_core/model.h — the Active Shape Model (Cootes et al. 1995, with the multi-resolution
// search of Cootes, Taylor & Lanitis 1994): a point distribution model of the shape plus, for
// every landmark at every pyramid level, a statistical model of the image around it.
//
// The model is a plain value. trainer/ makes it (train.h there), model_io.h reads and writes it
// (the data-schema container, format "avateer.asm"), search.h fits it to an image.
//
// Coordinates (tested in tests/tracker):
// - Image shapes: N x 2 matrices, row i = landmark i, pixels of the full-resolution image, x right,
//   y DOWN, 0-based pixel centres (pixel (0, 0)'s centre is at (0, 0)).
// - Model frame: the mean shape is centred (centroid 0), of unit RMS radius, y DOWN like the
//   image (shapes are never flipped vertically anywhere in the ASM), upright faces upright.
//   A shape vector is (x0, y0, x1, y1, ...): 2N values.
// - An image shape is  similarity(mean + P b)  with b clamped to +-clamp_sigmas * sqrt(lambda).
// - Pyramid level l is the grey image after cv::pyrDown l times; level 0 is full size. pyrDown's
//   output pixel (x, y) is centred on input pixel (2x, 2y), so a point p at level 0 is at
//   p / 2^l at level l, exactly, with 0-based pixel centres. Training and search both use it.
//
// Thread safety: value types.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace avateer::asm_core {

inline constexpr std::string_view kModelFormat = "avateer.asm";
// Version 1: profile models only. Version 2 adds the regression cascade (an optional block; a
// model without one is still written as version 1, byte for byte as before).
inline constexpr std::uint32_t kModelFormatVersion = 2;
inline constexpr std::uint32_t kProfileModelFormatVersion = 1;

// Eigen's == asserts on matrices of different sizes: compare the sizes first.
template <class A, class B>
bool same_matrix(const A& a, const B& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
}

// The point distribution model.
struct ShapeModel {
  Eigen::VectorXd mean;          // 2N, model frame (see above)
  Eigen::MatrixXd eigenvectors;  // 2N x M, orthonormal columns, in order of eigenvalue
  Eigen::VectorXd eigenvalues;   // M, descending, > 0 (model-frame units squared)
  double clamp_sigmas = 3.0;     // b_k is clamped to +-clamp_sigmas * sqrt(eigenvalues_k)

  int landmark_count() const { return static_cast<int>(mean.size() / 2); }
  int mode_count() const { return static_cast<int>(eigenvalues.size()); }
  bool operator==(const ShapeModel& o) const {
    return same_matrix(mean, o.mean) && same_matrix(eigenvectors, o.eigenvectors) && same_matrix(eigenvalues, o.eigenvalues) &&
           clamp_sigmas == o.clamp_sigmas;
  }
};

enum class ProfileKind : std::uint8_t {
  kNormal1d = 1,  // normalised grey-level derivative profile along the landmark's normal
  kPatch2d = 2,   // a 2D descriptor on a square grid around the landmark (interior points)
};

// The model of one landmark's image neighbourhood at one level: its mean descriptor and the
// inverse of its regularised covariance, so the cost of a candidate descriptor g is the
// Mahalanobis distance (g - mean)^T inv_covariance (g - mean).
struct ProfileModel {
  Eigen::VectorXd mean;            // D
  Eigen::MatrixXd inv_covariance;  // D x D, symmetric positive definite
  bool operator==(const ProfileModel& o) const { return same_matrix(mean, o.mean) && same_matrix(inv_covariance, o.inv_covariance); }
};

struct ProfileLevel {
  int half_length = 4;        // 1D: samples each side of the landmark (profile of 2k+1)
  int search_half_range = 4;  // 1D: candidate offsets -r..r along the normal, in level pixels
  // 2D (kPatch2d) landmarks: the grid is (2h+1) x (2h+1) points, 1 level pixel apart, in the
  // shape's axes, and candidates are offsets -r..r along both axes (profile.h). Added by the ASM
  // search work (profile.h, search.h); the 2D grid is kept smaller than the 1D profile because
  // its descriptor has 2 (2h+1)^2 values and there are (2r+1)^2 candidates.
  int patch_half_size = 2;             // h >= 1
  int patch_search_half_range = 2;     // r >= 1
  std::vector<ProfileKind> kinds;      // N, the descriptor each landmark uses at this level
  std::vector<ProfileModel> profiles;  // N
  // The mean over training images and landmarks of the Mahalanobis cost at the true landmark
  // positions (in-sample). search.h's fit quality is train_cost_mean / (the fit's mean cost),
  // capped at 1. 0 when unknown (then the quality is reported as 0).
  double train_cost_mean = 0;
  bool operator==(const ProfileLevel&) const = default;
};

// Where the normal along which a landmark's 1D profile is sampled comes from.
struct LandmarkInfo {
  // Mirror partner of each landmark (itself on the midline): the flip map.
  std::vector<int> mirror;  // N
  // The two landmarks whose difference is the local contour tangent (the normal is perpendicular
  // to shape[next] - shape[prev]); -1 when the landmark has no contour (then model_normals is used).
  std::vector<std::array<int, 2>> neighbours;  // N
  // A fixed unit normal in the model frame for landmarks without contour neighbours (dense
  // templates: from the template topology), rotated with the shape's similarity at search time.
  Eigen::MatrixX2d model_normals;  // N x 2 (zero rows where neighbours are used)
  Eigen::VectorXd weights;         // N, > 0: weight of each landmark in the shape fit
  bool operator==(const LandmarkInfo& o) const {
    return mirror == o.mirror && neighbours == o.neighbours && same_matrix(model_normals, o.model_normals) && same_matrix(weights, o.weights);
  }
};

// How a face box (from the detector, search.h) places the mean shape: the mean's centroid at
// box centre + (dx, dy) * box width, its RMS radius = scale * box width.
struct BoxPlacement {
  std::string detector = "haarcascade_frontalface_alt2";  // the cascade the statistics are for
  double dx = 0, dy = 0, scale = 0.3;
  bool operator==(const BoxPlacement&) const = default;
};

// ---- The regression cascade (cascade.h) ----------------------------------------------------------
// The search of version-2 models: a few stages, each reading a gradient-histogram descriptor at
// K landmarks in a frame normalised by the current shape's similarity and mapping it linearly to an
// update of the shape model's coefficients (pose and b). cascade.h says exactly how.

// The descriptor of one landmark: cells x cells spatial cells of `bins` gradient orientations
// (0..2 pi, signed) each; D = cells^2 bins values.
struct HatLayout {
  int cells = 4;  // 1..8
  int bins = 8;   // 2..16
  int size() const { return cells * cells * bins; }
  bool operator==(const HatLayout&) const = default;
};

struct CascadeStage {
  // The normalised frame: the mean shape's RMS radius in this stage's frame, pixels (> 0).
  double frame_radius = 32;
  // Half the side of each descriptor's square patch, in mean-shape RMS radii (> 0).
  double patch_half = 0.3;
  // The linear map: update = regressor^T [phi; 1], phi the K D descriptor values. (K D + 1) x U,
  // U = 4 + M: a similarity's four parameters and the change of b (cascade.h).
  Eigen::MatrixXf regressor;
  bool operator==(const CascadeStage& o) const {
    return frame_radius == o.frame_radius && patch_half == o.patch_half && same_matrix(regressor, o.regressor);
  }
};

struct RegressionCascade {
  std::vector<int> feature_landmarks;  // K >= 1 different landmark indices whose descriptors are read
  HatLayout hat;
  std::vector<CascadeStage> stages;  // >= 1, applied in order
  // The off-face test (cascade.h): score = quality_weights^T [phi; 1] - quality_threshold with phi
  // read at the fitted shape in the last stage's frame; a fit whose score is below 0 is off the
  // face. Empty weights: no test (quality reported as 1).
  Eigen::VectorXf quality_weights;  // empty or K D + 1
  double quality_threshold = 0;
  bool operator==(const RegressionCascade& o) const {
    return feature_landmarks == o.feature_landmarks && hat == o.hat && stages == o.stages && same_matrix(quality_weights, o.quality_weights) &&
           quality_threshold == o.quality_threshold;
  }
};

// A dense model's template.
struct TemplateLink {
  std::string id;               // manifest id
  std::string manifest_sha256;  // lower-case hex of the manifest file's bytes at training time
  bool operator==(const TemplateLink&) const = default;
};

struct AsmModel {
  ShapeModel shape;
  // levels[l] for pyramid level l; levels[0] is full size. Empty in a model with a cascade only.
  std::vector<ProfileLevel> levels;
  LandmarkInfo landmarks;
  BoxPlacement box;
  std::optional<TemplateLink> template_link;  // set for dense models
  // The 68-point correspondence: ibug68[k] = the landmark that is iBUG point k (0-based, 300-W
  // order). For a 68-point model, 0..67.
  std::vector<int> ibug68;
  std::string training_options_json;  // the options the model was trained with, as JSON
  // Added by the ASM search work: training and search both sample a face in its region
  // (profile.h, extract_face_region): the image resampled so that the face's RMS radius about its
  // centroid is `face_radius` pixels at level 0, so profiles are learned and searched at one face
  // size whatever the photo's resolution. > 0.
  double face_radius = 64;
  // Version 2: the regression search. When set, search.h runs it instead of the profile search
  // (levels may then be empty).
  std::optional<RegressionCascade> cascade;

  int landmark_count() const { return shape.landmark_count(); }
  bool operator==(const AsmModel&) const = default;
};

}  // namespace avateer::asm_core
