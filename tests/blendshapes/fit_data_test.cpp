// The sparse fit on real points: every photo of faces68 (21, human 68-point ground truth), fitted
// pose-only with a rigid 68-vertex template, pinhole and weak perspective.
//
// No template with an ibug68 map exists yet, so the template is built here, leave-one-out: for
// photo p, the Procrustes mean of the OTHER 20 photos' points (so p is never fitted with its own
// shape), eye line levelled, scaled to an outer-eye distance of 9 cm, y flipped to template y-up,
// and given a smooth depth (an ellipsoidal cap over the points' box plus a nose bump at point 30).
// It goes through ibug68_points and fit_sparse exactly as the default template does in the second
// test below (the real target).
//
// What is asserted, and why:
// - every fit converges (a Ceres tolerance met, not the iteration limit), both cameras;
// - weak perspective: the fit's RMS is at most the RMS of the best 2D similarity of the template's
//   (x, -y) onto the points. Proof: with R a rotation about the viewing axis, the weak projection
//   cx + f (s R p + t) is exactly such a similarity, so the pose fit contains it; the closed-form
//   start evaluates that least-squares similarity as one candidate and keeps the better, and
//   Levenberg-Marquardt never accepts a step that raises the cost;
// - pinhole: the RMS never exceeds that of its own start, and the mean NME stays within 10% of the
//   weak-perspective mean NME: at focal = max(W, H) these faces sit 0.49-2.7 m away, 6-35 times the
//   template's depth (about 7.6 cm), so perspective changes the projected shape by a few percent at
//   most (it measured 0.0982 against 0.0991: the pinhole's extra freedom slightly helps).
// NME = RMS residual / inter-ocular distance (outer eye corners, points 36 and 45).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/blendshapes/reconstruct_face.h"
#include "avateer/data_schema/ibug_pts.h"
#include "testing.h"

namespace avateer::face {
namespace {

struct Photo {
  std::string name;
  Eigen::MatrixX2d points;  // 68 x 2, 0-based pixels
  int width = 0, height = 0;
};

std::vector<Photo> load_photos(const std::filesystem::path& root) {
  std::vector<Photo> photos;
  for (const char* folder : {"helen", "lfpw", "300vw"}) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(root / folder)) {
      if (e.path().extension() == ".pts") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& pts : files) {
      Photo p;
      p.name = std::string(folder) + "/" + pts.stem().string();
      auto read = schema::read_pts(pts);
      EXPECT_TRUE(read) << read.error().message();
      if (!read) continue;
      p.points = *read;
      for (const char* ext : {".jpg", ".png"}) {
        std::filesystem::path image = pts;
        image.replace_extension(ext);
        if (!std::filesystem::exists(image)) continue;
        const cv::Mat m = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
        p.width = m.cols;
        p.height = m.rows;
      }
      EXPECT_GT(p.width, 0) << p.name << ": no image";
      photos.push_back(p);
    }
  }
  return photos;
}

// Centroid at 0, RMS radius 1.
Eigen::MatrixX2d normalised(const Eigen::MatrixX2d& s) {
  const Eigen::MatrixX2d c = s.rowwise() - s.colwise().mean();
  return c / std::sqrt(c.rowwise().squaredNorm().mean());
}

// Generalised Procrustes mean of every photo but `skip`, in image axes (y down), eye line level.
Eigen::MatrixX2d procrustes_mean(const std::vector<Photo>& photos, std::size_t skip) {
  std::vector<Eigen::MatrixX2d> shapes;
  for (std::size_t k = 0; k < photos.size(); ++k) {
    if (k != skip) shapes.push_back(normalised(photos[k].points));
  }
  Eigen::MatrixX2d mean = shapes.front();
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::MatrixX2d sum = Eigen::MatrixX2d::Zero(68, 2);
    for (const Eigen::MatrixX2d& s : shapes) sum += numerics::fit_similarity_2d(s, mean).value().apply(s);
    mean = normalised(sum / static_cast<double>(shapes.size()));
  }
  const Eigen::RowVector2d eye = mean.row(45) - mean.row(36);
  numerics::Similarity2d level;
  const double angle = -std::atan2(eye.y(), eye.x());
  level.a = std::cos(angle);
  level.b = std::sin(angle);
  return level.apply(mean);
}

// The rigid 68-vertex template of the header comment.
FaceTemplate rigid_template(const Eigen::MatrixX2d& mean) {
  constexpr double kOuterEyeDistanceM = 0.09;
  const double c = kOuterEyeDistanceM / (mean.row(45) - mean.row(36)).norm();
  FaceTemplate t;
  t.manifest.id = "faces68_mean";
  t.manifest.mesh_file = "faces68_mean.obj";
  t.manifest.vertex_count = 68;
  t.manifest.units = "m";
  for (int k = 0; k < 68; ++k) t.manifest.ibug68.push_back(k);
  t.manifest.chin_anchor = 8;
  t.neutral.resize(68, 3);
  t.neutral.col(0) = c * mean.col(0);
  t.neutral.col(1) = -c * mean.col(1);  // image y down -> template y up
  const Eigen::Vector2d lo = t.neutral.leftCols<2>().colwise().minCoeff(), hi = t.neutral.leftCols<2>().colwise().maxCoeff();
  const Eigen::Vector2d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const Eigen::Vector2d nose = t.neutral.row(30).leftCols<2>().transpose();
  for (int k = 0; k < 68; ++k) {
    const double x = (t.neutral(k, 0) - mid.x()) / (1.02 * half.x()), y = (t.neutral(k, 1) - mid.y()) / (1.02 * half.y());
    const double d2 = (t.neutral.row(k).leftCols<2>().transpose() - nose).squaredNorm();
    const double sigma = 0.25 * kOuterEyeDistanceM;
    t.neutral(k, 2) = 0.8 * half.x() * std::sqrt(std::max(0.0, 1 - x * x - y * y)) + 0.02 * std::exp(-d2 / (2 * sigma * sigma));
  }
  return t;
}

TEST(FitData, PoseOnlyFitOfEveryFaces68Photo) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  const std::vector<Photo> photos = load_photos(root);
  ASSERT_EQ(photos.size(), 21u);
  double sum_weak = 0, sum_pin = 0, sum_sim = 0, worst_weak = 0, worst_pin = 0;
  std::cout << std::fixed << std::setprecision(4);
  for (std::size_t p = 0; p < photos.size(); ++p) {
    const Photo& photo = photos[p];
    const FaceTemplate t = rigid_template(procrustes_mean(photos, p));
    ASSERT_TRUE(validate(t)) << validate(t).error().message();
    const std::vector<SparsePoint> pts = ibug68_points(t, photo.points).value();
    const double iod = (photo.points.row(36) - photo.points.row(45)).norm();

    // The 2D similarity baseline: the template's (x, -y), in image axes.
    Eigen::MatrixX2d flat(68, 2);
    flat.col(0) = t.neutral.col(0);
    flat.col(1) = -t.neutral.col(1);
    const numerics::Similarity2d sim = numerics::fit_similarity_2d(flat, photo.points).value();
    const double rms_sim = std::sqrt((sim.apply(flat) - photo.points).rowwise().squaredNorm().mean());

    schema::Camera cam;
    cam.focal_px = std::max(photo.width, photo.height);
    cam.principal_px = {(photo.width - 1) / 2.0, (photo.height - 1) / 2.0};
    auto pin = fit_sparse(t, pts, cam);
    cam.model = schema::CameraModel::kWeakPerspective;
    auto weak = fit_sparse(t, pts, cam);
    ASSERT_TRUE(pin) << photo.name << ": " << pin.error().message();
    ASSERT_TRUE(weak) << photo.name << ": " << weak.error().message();
    EXPECT_TRUE(pin->converged) << photo.name << ": " << pin->report();
    EXPECT_TRUE(weak->converged) << photo.name << ": " << weak->report();
    EXPECT_LE(weak->rms_px, rms_sim * (1 + 1e-9) + 1e-9) << photo.name;
    EXPECT_LE(pin->rms_px, pin->initial_rms_px * (1 + 1e-9)) << photo.name;
    EXPECT_EQ(pin->behind_camera, 0) << photo.name;

    const double nme_pin = pin->rms_px / iod, nme_weak = weak->rms_px / iod, nme_sim = rms_sim / iod;
    sum_pin += nme_pin;
    sum_weak += nme_weak;
    sum_sim += nme_sim;
    worst_pin = std::max(worst_pin, nme_pin);
    worst_weak = std::max(worst_weak, nme_weak);
    const Eigen::AngleAxisd r(pin->pose.rotation);
    std::cout << "[fit-data] " << std::left << std::setw(20) << photo.name << " IOD " << std::setw(9) << iod << " NME pinhole " << nme_pin
              << " (start " << pin->initial_rms_px / iod << ", " << pin->iterations << " it, " << r.angle() * 180 / M_PI << " deg, depth "
              << -pin->pose.translation.z() << " m)  weak " << nme_weak << "  2D similarity " << nme_sim << "\n";
  }
  const double n = static_cast<double>(photos.size());
  std::cout << "[fit-data] mean NME: pinhole " << sum_pin / n << " (worst " << worst_pin << "), weak " << sum_weak / n << " (worst " << worst_weak
            << "), 2D similarity of the same template " << sum_sim / n << "\n";
  EXPECT_LE(sum_pin / n, 1.1 * sum_weak / n);
}

// The real target: the generated default template (default_template.h, with its ibug68 map and its
// blendshapes) fitted to every photo, in three chained stages, each started where the previous one
// ended (its pose and weights): A pose only; B + the expression shapes; C + the anthropometric ones.
// Default prior (1 px per unit weight), default bounds, pinhole at focal max(W, H).
// Asserted: every stage converges; B's RMS <= A's, and C's final cost <= B's. Proof: a stage starts
// at the previous optimum with the new weights at 0, where their prior costs nothing and the shape
// is unchanged, so its starting cost is the previous final cost (A has no prior: B's start equals
// A's point cost); Levenberg-Marquardt only accepts steps that lower the cost, and a point cost is
// at most the cost it is part of.
TEST(FitData, DefaultTemplateFitOfEveryFaces68Photo) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  const std::vector<Photo> photos = load_photos(root);
  ASSERT_EQ(photos.size(), 21u);
  const FaceTemplate t = generate_default_template();
  ASSERT_TRUE(validate(t)) << validate(t).error().message();
  double sum[3] = {0, 0, 0}, worst[3] = {0, 0, 0};
  std::cout << std::fixed << std::setprecision(4);
  for (const Photo& photo : photos) {
    const std::vector<SparsePoint> pts = ibug68_points(t, photo.points).value();
    const double iod = (photo.points.row(36) - photo.points.row(45)).norm();
    schema::Camera cam;
    cam.focal_px = std::max(photo.width, photo.height);
    cam.principal_px = {(photo.width - 1) / 2.0, (photo.height - 1) / 2.0};
    FitOptions o;
    auto a = fit_sparse(t, pts, cam, o);
    ASSERT_TRUE(a) << photo.name << ": " << a.error().message();
    o.initial_pose = a->pose;
    o.groups = {schema::BlendshapeGroup::kExpression};
    auto b = fit_sparse(t, pts, cam, o);
    ASSERT_TRUE(b) << photo.name << ": " << b.error().message();
    o.initial_pose = b->pose;
    o.initial_weights = b->weights;
    o.groups.push_back(schema::BlendshapeGroup::kAnthropometric);
    auto c = fit_sparse(t, pts, cam, o);
    ASSERT_TRUE(c) << photo.name << ": " << c.error().message();
    for (const FitResult* r : {&*a, &*b, &*c}) EXPECT_TRUE(r->converged) << photo.name << ": " << r->report();
    EXPECT_LE(b->rms_px, a->rms_px * (1 + 1e-9)) << photo.name;
    EXPECT_LE(c->final_cost, b->final_cost * (1 + 1e-9)) << photo.name;
    const double nme[3] = {a->rms_px / iod, b->rms_px / iod, c->rms_px / iod};
    for (int k = 0; k < 3; ++k) {
      sum[k] += nme[k];
      worst[k] = std::max(worst[k], nme[k]);
    }
    std::cout << "[fit-default] " << std::left << std::setw(20) << photo.name << " NME pose " << nme[0] << "  +expr " << nme[1] << " ("
              << b->iterations << " it)  +anthro " << nme[2] << " (" << c->iterations << " it, " << c->solved.size() << " shapes)\n";
  }
  const double n = static_cast<double>(photos.size());
  std::cout << "[fit-default] mean NME (worst): pose only " << sum[0] / n << " (" << worst[0] << "), + expressions " << sum[1] / n << " (" << worst[1]
            << "), + anthropometric " << sum[2] / n << " (" << worst[2] << ")\n";
  // Regression guards, not targets: measured 0.0797 / 0.0720 / 0.0536 (README). Each richer
  // shape space must keep covering real faces better than the one before.
  EXPECT_LT(sum[2] / n, sum[1] / n);
  EXPECT_LT(sum[1] / n, sum[0] / n);
  EXPECT_LT(sum[2] / n, 0.06) << "mean NME with every shape";
}

// The dense annotation of each photo from its 68 points (fit_annotation.h): the 68 vertices land
// on the ground truth, the other 1,318 follow smoothly, and the annotation is valid.
TEST(FitData, DenseAnnotationOfEveryFaces68PhotoLandsOnItsPoints) {
  AVATEER_REQUIRE_DATA(root, "faces68");
  const std::vector<Photo> photos = load_photos(root);
  const FaceTemplate t = generate_default_template();
  double fit_sum = 0;
  for (const Photo& photo : photos) {
    SCOPED_TRACE(photo.name);
    auto f = fit_annotation(t, ibug68_points(t, photo.points).value(), photo.width, photo.height);
    ASSERT_TRUE(f) << f.error().message();
    const double iod = (photo.points.row(36) - photo.points.row(45)).norm();
    EXPECT_LT(f->landed_rms_px, 1e-6 * iod);
    EXPECT_EQ(f->face.landmarks.rows(), t.vertex_count());
    EXPECT_TRUE(f->face.landmarks.allFinite());
    EXPECT_EQ(f->face.origin, schema::AnnotationOrigin::kAutoFit);
    // Smooth: no vertex moves by more than the largest point correction plus a margin.
    const double largest = f->stages.back().residuals_px.maxCoeff();
    const Eigen::MatrixX3d fitted = evaluate_shape(t, f->face.weights).value();
    const Projection before = project(fitted, f->face.pose, f->face.camera);
    const double moved = (f->face.landmarks - before.pixels).rowwise().norm().maxCoeff();
    EXPECT_LT(moved, 2.0 * largest + 1.0) << "largest point residual " << largest << " px";
    int visible = 0;
    for (bool v : f->face.visible) visible += v;
    EXPECT_GT(visible, t.vertex_count() / 3);
    fit_sum += f->fit_rms_px / iod;
    std::cout << "[dense] " << std::left << std::setw(20) << photo.name << " fit NME " << f->fit_rms_px / iod << "  landed " << f->landed_rms_px
              << " px, " << f->face.offsets.size() << " offsets, largest move " << moved << " px, visible " << visible << "\n";
  }
  std::cout << "[dense] mean fit NME before landing " << fit_sum / photos.size() << "\n";
}

}  // namespace
}  // namespace avateer::face
