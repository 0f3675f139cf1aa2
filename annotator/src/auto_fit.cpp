// auto_fit_image (auto_fit.h); the sparse sources are the tracker's.
#include "avateer/annotator/auto_fit.h"

#include <opencv2/imgcodecs.hpp>

#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/data_schema/files.h"

namespace fs = std::filesystem;

namespace avateer::annotator {
Result<std::unique_ptr<SparseSource>> dlib_sparse_source(const fs::path& predictor) { return tracker::dlib_landmark_source(predictor); }
Result<std::unique_ptr<SparseSource>> asm_sparse_source(const fs::path& model) { return tracker::asm_landmark_source(model); }

Result<AutoFitResult> auto_fit_image(const fs::path& image, const face::FaceTemplate& t, SparseSource& source) {
  auto bytes = schema::read_file(image, std::size_t{256} << 20);
  if (!bytes) return bytes.error();
  const std::vector<unsigned char> raw(bytes->begin(), bytes->end());
  const cv::Mat bgr = raw.empty() ? cv::Mat() : cv::imdecode(raw, cv::IMREAD_COLOR);
  if (bgr.empty()) return Error(ErrorKind::kIo, image.string(), "image", "cannot be decoded as an image");
  auto faces = source.find_faces(bgr);
  if (!faces) return Error(faces.error().kind(), image.string(), faces.error().field(), faces.error().what());
  AutoFitResult r;
  r.annotation.image = {image.filename().string(), bgr.cols, bgr.rows, schema::sha256_hex(*bytes)};
  r.annotation.template_ref = {t.manifest.id, t.vertex_count()};
  for (std::size_t k = 0; k < faces->size(); ++k) {
    auto pts = face::ibug68_points(t, (*faces)[k]);
    if (!pts) return pts.error();
    auto fitted = face::fit_annotation(t, *pts, bgr.cols, bgr.rows);
    if (!fitted) return Error(fitted.error().kind(), image.string(), "faces[" + std::to_string(k) + "]." + fitted.error().field(), fitted.error().what());
    r.annotation.faces.push_back(fitted->face);
    r.faces.push_back({(*faces)[k], fitted->fit_rms_px});
  }
  return r;
}

}  // namespace avateer::annotator
