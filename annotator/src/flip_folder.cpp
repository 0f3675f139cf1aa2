// flip_photo / flip_folder (flip_folder.h).
#include "avateer/annotator/flip_folder.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "avateer/annotator/photo_folder.h"
#include "avateer/blendshapes/flip.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/files.h"

namespace fs = std::filesystem;

namespace avateer::annotator {

Result<FlipOutcome> flip_photo(const fs::path& image, const face::FaceTemplate& t, bool force, const std::optional<fs::path>& out) {
  const std::string stem = image.stem().string();
  if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, "_flip") == 0) return FlipOutcome::kIsFlip;
  fs::path annotation = schema::annotation_path_for_image(image, out);
  std::error_code ec;
  if (out && !fs::exists(annotation, ec)) annotation = schema::annotation_path_for_image(image);
  if (!fs::exists(annotation, ec)) return FlipOutcome::kNoAnnotation;
  const fs::path out_image = out ? *out / schema::flipped_image_path(image).filename() : schema::flipped_image_path(image);
  const fs::path out_annotation = schema::annotation_path_for_image(out_image);
  if (!force && (fs::exists(out_image) || fs::exists(out_annotation))) return FlipOutcome::kExists;

  auto a = schema::read_annotation(annotation);
  if (!a) return a.error();
  if (a->template_ref.id != t.manifest.id || a->template_ref.vertex_count != t.vertex_count()) {
    return Error(ErrorKind::kInvalid, annotation.string(), "template",
                 "annotated with \"" + a->template_ref.id + "\", but the template given is \"" + t.manifest.id + "\"");
  }
  auto bytes = schema::read_file(image, std::size_t{256} << 20);
  if (!bytes) return bytes.error();
  const cv::Mat pixels = cv::imdecode(std::vector<unsigned char>(bytes->begin(), bytes->end()), cv::IMREAD_UNCHANGED);
  if (pixels.empty()) return Error(ErrorKind::kIo, image.string(), "image", "cannot be decoded as an image");
  if (pixels.cols != a->image.width || pixels.rows != a->image.height) {
    return Error(ErrorKind::kInvalid, annotation.string(), "image.width",
                 "the annotation says " + std::to_string(a->image.width) + " x " + std::to_string(a->image.height) + ", the image is " +
                     std::to_string(pixels.cols) + " x " + std::to_string(pixels.rows));
  }
  cv::Mat mirrored;
  cv::flip(pixels, mirrored, 1);
  std::vector<unsigned char> encoded;
  if (!cv::imencode(image.extension().string(), mirrored, encoded)) {
    return Error(ErrorKind::kIo, out_image.string(), "image", "cannot encode as " + image.extension().string());
  }
  const std::string_view view(reinterpret_cast<const char*>(encoded.data()), encoded.size());
  auto flipped = face::flip_annotation(*a, annotation.filename().string(), t.manifest.symmetry, schema::sha256_hex(view));
  if (!flipped) return Error(flipped.error().kind(), annotation.string(), flipped.error().field(), flipped.error().what());
  flipped->image.path = out_image.filename().string();
  if (Status s = schema::write_file_atomic(out_image, view); !s) return s.error();
  if (Status s = schema::write_annotation(out_annotation, *flipped); !s) return s.error();
  return FlipOutcome::kWritten;
}

Result<FlipFolderReport> flip_folder(const fs::path& folder, const face::FaceTemplate& t, bool force, const std::optional<fs::path>& out) {
  auto photos = scan_photo_folder(folder);
  if (!photos) return photos.error();
  FlipFolderReport r;
  for (const PhotoEntry& p : *photos) {
    auto o = flip_photo(p.image, t, force, out);
    if (!o) {
      r.problems.push_back(o.error());
      continue;
    }
    r.written += *o == FlipOutcome::kWritten;
    r.existed += *o == FlipOutcome::kExists;
    r.unannotated += *o == FlipOutcome::kNoAnnotation;
  }
  return r;
}

}  // namespace avateer::annotator
