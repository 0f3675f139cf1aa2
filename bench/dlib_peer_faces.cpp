#include "dlib_peer_faces.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/asm_core/profile.h"
#include "avateer/trainer/flip.h"

namespace avateer::bench {

Result<LoadedFaces> load_faces(const std::vector<std::filesystem::path>& inputs) {
  Result<trainer::LabelledData> d = trainer::load_labelled_data(inputs);
  if (!d) return d.error();
  LoadedFaces out;
  out.problems = std::move(d->problems);
  for (trainer::LabelledFace& lf : d->faces) {
    Face f;
    f.name = lf.name;
    f.group = lf.group;
    f.bgr = cv::imread(lf.image.string(), cv::IMREAD_COLOR);
    if (f.bgr.empty()) {  // decoded once by the loader: only a file changed since
      out.problems.push_back(Error(ErrorKind::kIo, lf.image.string(), "image", "OpenCV cannot read the image"));
      continue;
    }
    cv::cvtColor(f.bgr, f.gray, cv::COLOR_BGR2GRAY);
    f.truth = lf.truth68;
    out.faces.push_back(std::move(f));
    out.labelled.push_back(std::move(lf));
  }
  return out;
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
    r = cv::Rect(static_cast<int>(std::lround(r.x / 2.0)), static_cast<int>(std::lround(r.y / 2.0)), static_cast<int>(std::lround(r.width / 2.0)),
                 static_cast<int>(std::lround(r.height / 2.0)));
  }
  face.box = best_match(found, truth_box);
  face.box_from_2x = face.box.has_value();
}

Eigen::MatrixX2d mirror_points(const Eigen::MatrixX2d& p, int width) {
  return trainer::flip_shape(p, width, asm_core::ibug68_mirror()).value();  // 68 points: cannot fail
}

cv::Rect mirror_box(const cv::Rect& b, int width) { return {width - b.x - b.width, b.y, b.width, b.height}; }

cv::Rect BoxFromPoints::apply(const Eigen::MatrixX2d& points) const {
  const cv::Rect b = bounding_box(points);
  const double cx = b.x + 0.5 * b.width + dx * b.width, cy = b.y + 0.5 * b.height + dy * b.height;
  const double w = sw * b.width, h = sh * b.height;
  return {static_cast<int>(std::lround(cx - 0.5 * w)), static_cast<int>(std::lround(cy - 0.5 * h)), static_cast<int>(std::lround(w)),
          static_cast<int>(std::lround(h))};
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
