// avateer/asm_core/cascade.h — the regression search of version-2 models: a cascade of linear
// regressions from gradient-histogram descriptors to updates of the Active Shape Model's
// coefficients. The shape model stays the point distribution model of model.h (the "A" in ASM);
// what replaces the 1D profiles and their Mahalanobis search is this.
//
// What it takes from whom (README, "A search that competes"):
// - stasm 4 (Milborrow & Nicolls 2014): keep the ASM shape model, replace the profiles by HAT
//   descriptors (SIFT-like gradient histograms on a grid around each landmark), and constrain every
//   update by the shape model.
// - SDM (Xiong & De la Torre 2013): a cascade of linear regressions, each trained on the shapes
//   the previous stages leave on perturbed starts, from the concatenated descriptors of all
//   landmarks to the shape update (jointly, not one landmark at a time).
// - dlib's ERT (Kazemi & Sullivan 2014): the features are read in a frame normalised by the
//   similarity from the mean shape to the current estimate, so the regressors never see the face's
//   position, size or in-plane rotation; starts are sampled around the detector's placement.
// No code of any of them is used.
//
// The state of a fit is the shape model's pose T (model frame -> image) and coefficients b: the
// shape is T(mean + P b). One stage (RegressionCascade::stages in order):
//   1. the stage's normalised frame: f = R Rot(-theta) (x - t) / s + c for T = (s, theta, t),
//      R = frame_radius pixels, c the centre of a square canvas (frame_half_side). The grey image
//      is resampled into the canvas (bilinear, border replicated), from a pyrDown octave when the
//      frame shrinks the image by more than 2 (no aliasing);
//   2. at each feature landmark k, its position in the frame p_k: a HAT descriptor (below) of the
//      square patch of half side h = patch_half R around p_k, concatenated into phi (K D values);
//   3. u = regressor^T [phi; 1]: U = 4 + M values, the update of the PDM's parameters:
//      (alpha, beta, tx, ty) a similarity S(p) = [1 + alpha, -beta; beta, 1 + alpha] p + (tx, ty)
//      in the model frame (model units), and db, M values;
//   4. T <- T o S (S applied first: a change of the face in its own frame), b <- b + db with every
//      b_k clamped to +-clamp_sigmas sqrt(lambda_k), so every shape is a plausible face. (alpha is
//      kept within [-0.5, 1] and beta within [-1, 1]: a stage never collapses or flips the face.)
// Only the K feature landmarks are placed per stage; the whole shape (N points, 1,386 for a dense
// model) is made once, at the end. update_toward() is the exact inverse of step 4: the u that
// moves a state onto another (the training's targets).
// A fit starts from a shape (the mean placed in a face box, or the previous frame's shape)
// conformed to the model (search.h conform_to_model: pose and b, clamped).
// Training (trainer/cascade_training.h) regresses, on many perturbed starts of every training face,
// the update that moves the start's state onto the true shape's own state (the truth conformed:
// update_toward), and moves every start with the same CascadeFitter the search uses, so training
// and search cannot disagree.
//
// The HAT descriptor (one landmark). Image gradients by central differences on the canvas; at every
// canvas pixel q of the patch (|q - p| <= h per axis; every other pixel in x and y when h >
// kHatDenseHalf), its magnitude m and direction a (atan2 of
// (gy, gx) in the canvas, 0..2 pi: y down, so a turns clockwise on screen) are spread trilinearly
// over the cells x cells grid (bilinear in position; cell centres at p + h ((2 i + 1) / cells - 1))
// and the bins (linear in angle, wrapping), weighted by exp(-|q - p|^2 / (2 h^2)). The D values
// (cell row-major, bin fastest) are divided by their Euclidean norm (plus 1e-6), clipped at
// kHatClip, and divided by their norm again (SIFT's normalisation).
//
// Quality (the off-face test). It reads the last stage's own descriptors phi (at the shape the last
// stage starts from, so it costs nothing more): score = quality_weights^T [phi; 1] -
// quality_threshold, and quality = 1 / (1 + exp(-score)): 0.5 at the threshold, above it on the
// face. The trainer labels its training fits by the NME of the shape the last stage ends at (off
// the face above 25%) and fixes the threshold on them.
//
//   Result<CascadeFitter> f = CascadeFitter::create(model);   // model must outlive it
//   f->set_image(image, centre, radius);                      // the grey region around the face
//   f->start(place_in_box(model, box));
//   for (int s = 0; s < f->stage_count(); ++s) f->run_stage(s);
//   use(f->shape(), f->quality());
//
// Thread safety: the free functions are pure; a CascadeFitter is one thread's.
// Failure: create fails (kInvalid, field named) when the model has no cascade or its parts
// disagree in size; set_image fails (kInvalid) on an empty image, one that is not 8-bit with 1, 3
// or 4 channels, or a non-finite centre or a radius that is not > 0; start fails on a shape of the
// wrong size, non-finite, or of zero size. The rest take valid stages as preconditions.
// Tests: tests/tracker/asm_cascade_test.cpp; trained cascades in tests/trainer/train_cascade_*.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "avateer/asm_core/model.h"
#include "avateer/data_schema/result.h"
#include "avateer/numerics/similarity_2d.h"

namespace avateer::asm_core {

// SIFT's clip of a normalised descriptor value: no single strong edge dominates.
inline constexpr float kHatClip = 0.2f;
// A patch whose half side exceeds this (pixels) is read at every other pixel in x and y: each of
// its cells still holds at least 4 x 4 samples with the default 4 x 4 cells, at a quarter of the cost.
inline constexpr double kHatDenseHalf = 8.0;
// Margin of the canvas beyond the mean shape's farthest point and the patch, in mean RMS radii:
// room for the shapes the model allows (b within its clamp) around the mean.
inline constexpr double kFrameMargin = 0.4;
// The region of interest around a face, in the start shape's RMS radii from its centroid: every
// canvas of a fit is read from it, so the shape may move this far before the image is replicated.
inline constexpr double kRoiHalfSize = 4.0;

// U, the values of an update: 4 + M.
inline Eigen::Index update_count(const ShapeModel& shape) { return 4 + shape.mode_count(); }

// Step 4's similarity S of an update u (u[0..3] = alpha, beta, tx, ty; alpha and beta limited).
numerics::Similarity2d update_similarity(const Eigen::VectorXd& u);

// The update u (4 + M values) that takes the state (pose, b) to (target_pose, target_b):
// S = pose^-1 o target_pose, db = target_b - b (before step 4's limits and clamp).
Eigen::VectorXd update_toward(const numerics::Similarity2d& pose, const Eigen::VectorXd& b, const numerics::Similarity2d& target_pose,
                              const Eigen::VectorXd& target_b);

// Half the side of a stage's square canvas, pixels: ceil((r_max + kFrameMargin + patch_half) R),
// r_max the largest distance of a mean-shape point from the origin (model units).
int frame_half_side(const ShapeModel& shape, const CascadeStage& stage);

// The similarity that maps image pixels into a stage's frame for a face at `pose` (model -> image):
// frame = result(image) (step 1 of the header comment; canvas centre at (half, half)).
numerics::Similarity2d image_to_frame(const numerics::Similarity2d& pose, const CascadeStage& stage, int half_side);

// The HAT descriptor of one patch from gradient images (CV_32FC1, same size: magnitude and
// direction in radians 0..2 pi) at `point` (canvas pixels) with half side `half` (pixels). Writes
// layout.size() values into out. Pixels of the patch outside the images count as zero gradient.
void hat_descriptor(const cv::Mat& magnitude, const cv::Mat& direction, const HatLayout& layout, const Eigen::Vector2d& point, double half,
                    float* out);

// Fits a cascade: the state (pose, b, shape), the image's grey region of interest and its octaves,
// the canvas and its gradients. After the first image of a size, no allocation beyond OpenCV's own.
class CascadeFitter {
 public:
  // `clamp_sigmas` > 0 overrides the model's; `conform_rounds` >= 1 as in search.h.
  static Result<CascadeFitter> create(const AsmModel& model, double clamp_sigmas = 0, int conform_rounds = 3);

  // The image a fit reads: its grey region of interest around a face centred at `centre` (image
  // pixels) of RMS radius `radius` (kRoiHalfSize radii each side, clipped to the image; a face
  // wholly outside the image reads the nearest edge).
  Status set_image(const cv::Mat& image, const Eigen::Vector2d& centre, double radius);

  // Conforms `shape` (N x 2 image pixels, b from 0) and makes it the state. False when it is the
  // wrong size, non-finite or of zero size.
  bool start(const Eigen::MatrixX2d& shape);
  // Sets the state directly (training; b of M values).
  void set_state(const numerics::Similarity2d& pose, const Eigen::VectorXd& b);

  // Steps 1-2 for stage `stage` at the current state: writes descriptor_size() values into phi.
  void describe(int stage, float* phi);
  // Step 4 with an update u (update_count() values).
  void update(const Eigen::VectorXd& u);
  // describe, regress_update and update.
  void run_stage(int stage);
  // Every stage from `first` on.
  void run(int first = 0);
  // The off-face test (header comment): its score from the descriptors the last stage read, when
  // the last stage has run since the state was last set (start, set_state, update); otherwise read
  // now, at the current state, as the last stage would. And the quality (1 without a test).
  double quality_score();
  double quality();

  const numerics::Similarity2d& pose() const;
  const Eigen::VectorXd& b() const;
  const Eigen::MatrixX2d& shape() const;  // N x 2 image pixels: pose(mean + P b), made when asked
  int stage_count() const;
  Eigen::Index descriptor_size() const;  // K D
  Eigen::Index update_count() const;     // U = 4 + M
  const cv::Mat& canvas() const;         // the last canvas describe() resampled (CV_8UC1)

  CascadeFitter(CascadeFitter&&) noexcept;
  CascadeFitter& operator=(CascadeFitter&&) noexcept;
  ~CascadeFitter();

 private:
  struct State;
  explicit CascadeFitter(std::unique_ptr<State> s);
  std::unique_ptr<State> s_;
};

// The update u of step 3 for descriptors phi: regressor^T [phi; 1]. Writes U values.
void regress_update(const CascadeStage& stage, const float* phi, Eigen::Index phi_size, Eigen::VectorXd& u);

// The off-face score of descriptors phi (see the header comment); 0 when the cascade has no test.
double quality_score(const RegressionCascade& cascade, const float* phi, Eigen::Index phi_size);
// 1 / (1 + exp(-score)).
double quality_of_score(double score);

}  // namespace avateer::asm_core
