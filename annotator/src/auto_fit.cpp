// auto_fit_image and the avateer-model sparse source (auto_fit.h); dlib's is in dlib_source.cpp.
#include "avateer/annotator/auto_fit.h"

#include <opencv2/imgcodecs.hpp>

#include "avateer/asm_core/landmarker.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/data_schema/files.h"

namespace fs = std::filesystem;

namespace avateer::annotator {
namespace {

class AsmSource final : public SparseSource {
 public:
  AsmSource(asm_core::Landmarker lm, std::string name) : lm_(std::move(lm)), name_(std::move(name)) {}
  Result<std::vector<Eigen::MatrixX2d>> find_faces(const cv::Mat& bgr) override {
    auto faces = lm_.find_faces(bgr);
    if (!faces) return faces.error();
    std::vector<Eigen::MatrixX2d> out;
    for (const auto& f : *faces) out.push_back(f.points68);
    return out;
  }
  std::string name() const override { return name_; }

 private:
  asm_core::Landmarker lm_;
  std::string name_;
};

}  // namespace

Result<std::unique_ptr<SparseSource>> asm_sparse_source(const fs::path& model) {
  auto m = asm_core::read_model(model);
  if (!m) return m.error();
  if (m->ibug68.size() != 68) return Error(ErrorKind::kInvalid, model.string(), "ibug68", "the model has no 68-point correspondence");
  auto lm = asm_core::Landmarker::create(std::move(m).value());
  if (!lm) return lm.error();
  return std::unique_ptr<SparseSource>(new AsmSource(std::move(lm).value(), "avateer model " + model.filename().string()));
}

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
