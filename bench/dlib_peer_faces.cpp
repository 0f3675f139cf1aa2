#include "dlib_peer_faces.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/asm_core/profile.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/flip.h"
#include "avateer/trainer/folds.h"
#include "avateer/trainer/import_ibug.h"

namespace avateer::bench {

Result<std::vector<Face>> load_faces(const std::filesystem::path& root) {
  Result<schema::DatasetManifest> d = trainer::import_ibug_folder(root, root);
  if (!d) return d.error();
  std::vector<Face> faces;
  for (const schema::DatasetItem& it : d->items) {
    Face f;
    f.name = it.image;
    f.group = trainer::fold_group_of(it.image);
    const std::filesystem::path image = root / it.image;
    f.bgr = cv::imread(image.string(), cv::IMREAD_COLOR);
    if (f.bgr.empty()) return Error(ErrorKind::kIo, image.string(), "", "OpenCV cannot read the image");
    cv::cvtColor(f.bgr, f.gray, cv::COLOR_BGR2GRAY);
    Result<Eigen::MatrixX2d> pts = schema::read_pts(root / it.annotation);
    if (!pts) return pts.error();
    if (pts->rows() != 68) {
      return Error(ErrorKind::kInvalid, (root / it.annotation).string(), "n_points",
                   "expected 68, found " + std::to_string(pts->rows()));
    }
    f.truth = std::move(*pts);
    faces.push_back(std::move(f));
  }
  return faces;
}

double iou(const cv::Rect& a, const cv::Rect& b) {
  const double inter = (a & b).area();
  const double uni = static_cast<double>(a.area()) + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

cv::Rect bounding_box(const Eigen::MatrixX2d& p) {
  const int x0 = static_cast<int>(std::floor(p.col(0).minCoeff())), y0 = static_cast<int>(std::floor(p.col(1).minCoeff()));
  const int x1 = static_cast<int>(std::ceil(p.col(0).maxCoeff())), y1 = static_cast<int>(std::ceil(p.col(1).maxCoeff()));
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

namespace {

std::optional<cv::Rect> best_match(const std::vector<cv::Rect>& found, const cv::Rect& truth_box) {
  std::optional<cv::Rect> best;
  double best_iou = kMinMatchIou;
  for (const cv::Rect& r : found) {
    const double v = iou(r, truth_box);
    if (v >= best_iou) {
      best_iou = v;
      best = r;
    }
  }
  return best;
}

}  // namespace

void detect_face(DlibDetector& detector, Face& face) {
  const cv::Rect truth_box = bounding_box(face.truth);
  face.box = best_match(detector.detect(face.bgr), truth_box);
  face.box_from_2x = false;
  if (face.box) return;
  cv::Mat big;
  cv::resize(face.bgr, big, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
  std::vector<cv::Rect> found = detector.detect(big);
  for (cv::Rect& r : found) {
    r = cv::Rect(static_cast<int>(std::lround(r.x / 2.0)), static_cast<int>(std::lround(r.y / 2.0)),
                 static_cast<int>(std::lround(r.width / 2.0)), static_cast<int>(std::lround(r.height / 2.0)));
  }
  face.box = best_match(found, truth_box);
  face.box_from_2x = face.box.has_value();
}

Eigen::MatrixX2d mirror_points(const Eigen::MatrixX2d& p, int width) {
  return trainer::flip_shape(p, width, asm_core::ibug68_mirror()).value();   // 68 points: cannot fail
}

cv::Rect mirror_box(const cv::Rect& b, int width) { return {width - b.x - b.width, b.y, b.width, b.height}; }

cv::Rect BoxFromPoints::apply(const Eigen::MatrixX2d& points) const {
  const cv::Rect b = bounding_box(points);
  const double cx = b.x + 0.5 * b.width + dx * b.width, cy = b.y + 0.5 * b.height + dy * b.height;
  const double w = sw * b.width, h = sh * b.height;
  return {static_cast<int>(std::lround(cx - 0.5 * w)), static_cast<int>(std::lround(cy - 0.5 * h)),
          static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h))};
}

BoxFromPoints calibrate_boxes(const std::vector<Face>& faces, const std::vector<int>& items) {
  BoxFromPoints c{0, 0, 0, 0, 0};
  for (int i : items) {
    const Face& f = faces[static_cast<std::size_t>(i)];
    if (!f.box) continue;
    const cv::Rect b = bounding_box(f.truth);
    const cv::Rect& d = *f.box;
    c.dx += ((d.x + 0.5 * d.width) - (b.x + 0.5 * b.width)) / b.width;
    c.dy += ((d.y + 0.5 * d.height) - (b.y + 0.5 * b.height)) / b.height;
    c.sw += static_cast<double>(d.width) / b.width;
    c.sh += static_cast<double>(d.height) / b.height;
    ++c.faces;
  }
  if (c.faces == 0) return {};
  c.dx /= c.faces;
  c.dy /= c.faces;
  c.sw /= c.faces;
  c.sh /= c.faces;
  return c;
}

}  // namespace avateer::bench
