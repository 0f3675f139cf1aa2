// auto_fit_image, auto_fit_image_points and the pts source (auto_fit.h); the other sparse
// sources are the tracker's.
#include "avateer/annotator/auto_fit.h"

#include <opencv2/imgcodecs.hpp>

#include "avateer/blendshapes/densify.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/ibug_pts.h"

namespace fs = std::filesystem;

namespace avateer::annotator {
namespace {

struct Photo {
  cv::Mat bgr;
  std::string sha256;
};

Result<Photo> read_photo(const fs::path& image) {
  auto bytes = schema::read_file(image, std::size_t{256} << 20);
  if (!bytes) return bytes.error();
  const std::vector<unsigned char> raw(bytes->begin(), bytes->end());
  Photo p{raw.empty() ? cv::Mat() : cv::imdecode(raw, cv::IMREAD_COLOR), schema::sha256_hex(*bytes)};
  if (p.bgr.empty()) return Error(ErrorKind::kIo, image.string(), "image", "cannot be decoded as an image");
  return p;
}

Result<AutoFitResult> fit_faces(const fs::path& image, const Photo& photo, const face::FaceTemplate& t,
                                const std::vector<Eigen::MatrixX2d>& faces68) {
  AutoFitResult r;
  r.annotation.image = {image.filename().string(), photo.bgr.cols, photo.bgr.rows, photo.sha256};
  r.annotation.template_ref = {t.manifest.id, t.vertex_count()};
  for (std::size_t k = 0; k < faces68.size(); ++k) {
    auto fitted = face::densify_68(t, faces68[k], photo.bgr.cols, photo.bgr.rows);
    if (!fitted)
      return Error(fitted.error().kind(), image.string(), "faces[" + std::to_string(k) + "]." + fitted.error().field(), fitted.error().what());
    r.annotation.faces.push_back(fitted->face);
    r.faces.push_back({faces68[k], fitted->fit_rms_px});
  }
  return r;
}

}  // namespace

Result<AutoFitResult> auto_fit_image(const fs::path& image, const face::FaceTemplate& t, SparseSource& source) {
  auto photo = read_photo(image);
  if (!photo) return photo.error();
  auto faces = source.find_faces(photo->bgr);
  if (!faces) return Error(faces.error().kind(), image.string(), faces.error().field(), faces.error().what());
  return fit_faces(image, *photo, t, *faces);
}

Result<AutoFitResult> auto_fit_image_points(const fs::path& image, const face::FaceTemplate& t, const std::vector<Eigen::MatrixX2d>& faces68) {
  auto photo = read_photo(image);
  if (!photo) return photo.error();
  return fit_faces(image, *photo, t, faces68);
}

fs::path pts_path_for_image(const fs::path& image) { return fs::path(image).replace_extension(".pts"); }

Result<Eigen::MatrixX2d> read_pts68(const fs::path& pts) {
  auto p = schema::read_pts(pts);
  if (!p) return p.error();
  if (p->rows() != 68)
    return Error(ErrorKind::kInvalid, pts.string(), "n_points", "expected the 68-point iBUG scheme, found " + std::to_string(p->rows()));
  return p;
}

}  // namespace avateer::annotator
