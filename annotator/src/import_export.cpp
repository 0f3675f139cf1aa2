#include "avateer/annotator/import_export.h"

#include <opencv2/imgcodecs.hpp>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/ibug_pts.h"

namespace avateer::annotator {
namespace fs = std::filesystem;

namespace {

// Size and content hash of an image file; reading it checks it decodes.
Result<schema::ImageRef> image_ref(const fs::path& image, const std::string& written_path) {
  auto hash = schema::sha256_file(image);
  if (!hash) return hash.error();
  cv::Mat m;
  try {
    m = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return Error(ErrorKind::kParse, image.string(), "", std::string("cannot decode the image: ") + e.what());
  }
  if (m.empty()) return Error(ErrorKind::kParse, image.string(), "", "cannot decode the image (damaged, or not an image)");
  return schema::ImageRef{written_path, m.cols, m.rows, *hash};
}

schema::AnnotatedFace imported_face(const Eigen::MatrixX2d& points, const schema::ImageRef& im) {
  schema::AnnotatedFace f;
  f.landmarks = points;
  f.visible.assign(static_cast<std::size_t>(points.rows()), true);
  f.camera.principal_px = {(im.width - 1) / 2.0, (im.height - 1) / 2.0};
  f.origin = schema::AnnotationOrigin::kImport;
  return f;
}

}  // namespace

std::string import_template_id(int n) { return n == 68 ? "ibug68" : "points" + std::to_string(n); }

Result<schema::Annotation> import_pts_annotation(const fs::path& image, const std::vector<fs::path>& pts_files) {
  auto ref = image_ref(image, image.filename().string());
  if (!ref) return ref.error();
  schema::Annotation a;
  a.image = *ref;
  for (const fs::path& p : pts_files) {
    auto pts = schema::read_pts(p);
    if (!pts) return pts.error();
    if (!a.faces.empty() && pts->rows() != a.template_ref.vertex_count) {
      return Error(ErrorKind::kInvalid, p.string(), "n_points",
                   "expected " + std::to_string(a.template_ref.vertex_count) + " points like the first file, found " + std::to_string(pts->rows()));
    }
    a.template_ref = {import_template_id(static_cast<int>(pts->rows())), static_cast<int>(pts->rows())};
    a.faces.push_back(imported_face(*pts, a.image));
  }
  if (a.faces.empty()) return Error(ErrorKind::kInvalid, image.string(), "pts_files", "no .pts file given");
  if (Status s = schema::validate(a); !s) return s.error().with_source(image.string());
  return a;
}

Result<std::vector<schema::Annotation>> import_dlib_annotations(const schema::DlibDataset& dataset, const fs::path& xml_folder) {
  std::vector<schema::Annotation> out;
  int n = -1;
  for (std::size_t i = 0; i < dataset.images.size(); ++i) {
    const schema::DlibImage& im = dataset.images[i];
    auto ref = image_ref(xml_folder / im.file, im.file);
    if (!ref) return ref.error();
    schema::Annotation a;
    a.image = *ref;
    for (std::size_t b = 0; b < im.boxes.size(); ++b) {
      const schema::DlibBox& box = im.boxes[b];
      if (box.ignore) continue;
      if (n < 0) n = static_cast<int>(box.parts.size());
      auto pts = schema::parts_as_points(box, n);
      if (!pts) {
        return Error(pts.error().kind(), "dlib dataset", "images[" + std::to_string(i) + "].box[" + std::to_string(b) + "]." + pts.error().field(),
                     pts.error().what());
      }
      a.faces.push_back(imported_face(*pts, a.image));
    }
    a.template_ref = {import_template_id(std::max(n, 1)), std::max(n, 1)};
    if (Status s = schema::validate(a); !s) return s.error().with_source(im.file);
    out.push_back(std::move(a));
  }
  return out;
}

Result<std::vector<fs::path>> export_pts(const schema::Annotation& a, const fs::path& folder) {
  std::vector<fs::path> written;
  const std::string stem = fs::path(a.image.path).stem().string();
  for (std::size_t k = 0; k < a.faces.size(); ++k) {
    const fs::path p = folder / (stem + "_face" + std::to_string(k) + ".pts");
    if (Status s = schema::write_pts(p, a.faces[k].landmarks); !s) return s.error();
    written.push_back(p);
  }
  return written;
}

Result<Eigen::MatrixX2d> points68(const schema::Annotation& a, std::size_t k, const face::FaceTemplate* t) {
  if (k >= a.faces.size()) return Error(ErrorKind::kInvalid, a.image.path, "faces", "no face " + std::to_string(k));
  const Eigen::MatrixX2d& l = a.faces[k].landmarks;
  if (a.template_ref.id == "ibug68" && l.rows() == 68) return l;
  if (!t || t->manifest.id != a.template_ref.id || t->vertex_count() != a.template_ref.vertex_count || t->manifest.ibug68.size() != 68) {
    return Error(ErrorKind::kInvalid, a.image.path, "template.id",
                 "a dense annotation of \"" + a.template_ref.id + "\": its template (with a 68-point map) is needed for 68 points");
  }
  Eigen::MatrixX2d p(68, 2);
  for (int i = 0; i < 68; ++i) p.row(i) = l.row(t->manifest.ibug68[static_cast<std::size_t>(i)]);
  return p;
}

std::size_t largest_face(const std::vector<Eigen::MatrixX2d>& faces68) {
  std::size_t best = 0;
  double best_area = -1;
  for (std::size_t k = 0; k < faces68.size(); ++k) {
    const Eigen::RowVector2d size = faces68[k].colwise().maxCoeff() - faces68[k].colwise().minCoeff();
    if (size.prod() > best_area) {
      best_area = size.prod();
      best = k;
    }
  }
  return best;
}

schema::DlibDataset export_dlib(const std::vector<schema::Annotation>& annotations, const std::string& name) {
  schema::DlibDataset d;
  d.name = name;
  for (const schema::Annotation& a : annotations) {
    schema::DlibImage im;
    im.file = a.image.path;
    im.width = a.image.width;
    im.height = a.image.height;
    for (const schema::AnnotatedFace& f : a.faces) {
      schema::DlibBox b;
      const Eigen::RowVector2d lo = f.landmarks.colwise().minCoeff(), hi = f.landmarks.colwise().maxCoeff();
      b.left = lo.x();
      b.top = lo.y();
      b.width = hi.x() - lo.x() + 1;
      b.height = hi.y() - lo.y() + 1;
      b.parts = schema::points_as_parts(f.landmarks);
      im.boxes.push_back(std::move(b));
    }
    d.images.push_back(std::move(im));
  }
  return d;
}

}  // namespace avateer::annotator
