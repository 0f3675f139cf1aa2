// load_labelled_faces and read_samples (training_data.h).
#include "avateer/data_schema/files.h"
#include "avateer/trainer/training_data.h"

#include <algorithm>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "avateer/blendshapes/fit_annotation.h"
#include "avateer/blendshapes/fit_sparse.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/dataset.h"
#include "avateer/data_schema/dlib_xml.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/folds.h"

namespace fs = std::filesystem;

namespace avateer::trainer {
namespace {

Error invalid(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, source, field, what);
}

// A dlib XML file: its first element (after the declaration and comments) is <dataset>.
bool looks_like_dlib_xml(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string head(512, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find("<dataset") != std::string::npos;
}

class Loader {
 public:
  explicit Loader(const DataOptions& o) : options_(o) {}

  std::vector<LabelledFace> faces;

  // One face with 68 points (a .pts or a dlib box): used as is, or densified.
  Status add_68(const fs::path& image, const fs::path& annotation, int face, const std::string& group, const Eigen::MatrixX2d& points) {
    LabelledFace f{image, annotation, face, group, points, points};
    if (options_.template_) {
      const face::FaceTemplate& t = *options_.template_;
      auto pts = face::ibug68_points(t, points);
      if (!pts) return Error(pts.error().kind(), annotation.string(), pts.error().field(), pts.error().what());
      const cv::Mat m = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
      if (m.empty()) return Error(ErrorKind::kIo, image.string(), "image", "cannot be read or decoded");
      auto fitted = face::fit_annotation(t, *pts, m.cols, m.rows);
      if (!fitted) return Error(fitted.error().kind(), annotation.string(), "fit: " + fitted.error().field(), fitted.error().what());
      f.shape = fitted->face.landmarks;
      f.densified = true;
      f.densify_rms_px = fitted->fit_rms_px;
    }
    faces.push_back(std::move(f));
    return Ok{};
  }

  Status add_pts(const fs::path& image, const fs::path& pts, const std::string& group) {
    auto p = schema::read_pts(pts);
    if (!p) return p.error();
    if (p->rows() != 68) return invalid(pts.string(), "n_points", "expected the 68-point iBUG scheme, found " + std::to_string(p->rows()));
    return add_68(image, pts, 0, group, *p);
  }

  // Every face of the annotation, or only face `only` (a dataset item's).
  Status add_annotation(const fs::path& image, const fs::path& json, const std::string& group, std::optional<int> only = std::nullopt) {
    auto a = schema::read_annotation(json);
    if (!a) return a.error();
    for (std::size_t k = 0; k < a->faces.size(); ++k) {
      if (only && static_cast<int>(k) != *only) continue;
      const schema::AnnotatedFace& af = a->faces[k];
      if (a->template_ref.id == "ibug68" && af.landmarks.rows() == 68) {
        if (Status s = add_68(image, json, static_cast<int>(k), group, af.landmarks); !s) return s;
        continue;
      }
      const face::FaceTemplate* t = options_.template_;
      if (!t) {
        return invalid(json.string(), "template.id",
                       "a dense annotation of template \"" + a->template_ref.id + "\": give --template to train on it");
      }
      if (a->template_ref.id != t->manifest.id || a->template_ref.vertex_count != t->vertex_count()) {
        return invalid(json.string(), "template", "annotated with \"" + a->template_ref.id + "\" (" + std::to_string(a->template_ref.vertex_count) +
                                                      " vertices), but the template is \"" + t->manifest.id + "\" (" +
                                                      std::to_string(t->vertex_count()) + ")");
      }
      if (t->manifest.ibug68.size() != 68) return invalid(t->manifest.id, "ibug68", "the template has no 68-point map");
      Eigen::MatrixX2d truth(68, 2);
      for (int i = 0; i < 68; ++i) truth.row(i) = af.landmarks.row(t->manifest.ibug68[static_cast<std::size_t>(i)]);
      faces.push_back(LabelledFace{image, json, static_cast<int>(k), group, af.landmarks, truth});
    }
    return Ok{};
  }

  Status add_dlib(const fs::path& xml, const fs::path& root) {
    auto d = schema::read_dlib_xml(xml);
    if (!d) return d.error();
    for (std::size_t i = 0; i < d->images.size(); ++i) {
      const fs::path image = xml.parent_path() / d->images[i].file;
      const std::string group = fold_group_of(fs::relative(image, root).generic_string());
      for (std::size_t b = 0; b < d->images[i].boxes.size(); ++b) {
        auto pts = schema::parts_as_points(d->images[i].boxes[b], 68);
        if (!pts) {
          return invalid(xml.string(), "images[" + std::to_string(i) + "].boxes[" + std::to_string(b) + "]", pts.error().what());
        }
        if (Status s = add_68(image, xml, static_cast<int>(b), group, *pts); !s) return s;
      }
    }
    return Ok{};
  }

  Status add_folder(const fs::path& root) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->is_regular_file()) files.push_back(it->path());
    }
    if (ec) return Error(ErrorKind::kIo, root.string(), "folder", ec.message());
    std::sort(files.begin(), files.end());
    const std::set<fs::path> present(files.begin(), files.end());
    for (const fs::path& f : files) {
      if (f.extension() == ".xml" && looks_like_dlib_xml(f)) {
        if (Status s = add_dlib(f, root); !s) return s;
        continue;
      }
      if (!schema::is_image_path(f)) continue;
      const std::string group = fold_group_of(fs::relative(f, root).generic_string());
      const fs::path json = schema::annotation_path_for_image(f);
      fs::path pts = f;
      pts.replace_extension(".pts");
      if (present.count(json)) {
        if (Status s = add_annotation(f, json, group); !s) return s;
      } else if (present.count(pts)) {
        if (Status s = add_pts(f, pts, group); !s) return s;
      }
      if (options_.progress) options_.progress(static_cast<int>(faces.size()), -1);
    }
    return Ok{};
  }

  Status add_dataset(const fs::path& manifest) {
    auto d = schema::read_dataset(manifest);
    if (!d) return d.error();
    const fs::path dir = manifest.parent_path();
    for (const schema::DatasetItem& it : d->items) {
      const fs::path image = dir / it.image, annotation = dir / it.annotation;
      if (annotation.extension() == ".pts") {
        if (Status s = add_pts(image, annotation, it.group); !s) return s;
      } else if (Status s = add_annotation(image, annotation, it.group, it.face); !s) {
        return s;
      }
    }
    return Ok{};
  }

 private:
  const DataOptions& options_;
};

}  // namespace

Result<std::vector<LabelledFace>> load_labelled_faces(const std::vector<fs::path>& inputs, const DataOptions& options) {
  if (inputs.empty()) return invalid("training data", "inputs", "no folder, XML or dataset given");
  Loader loader(options);
  for (const fs::path& in : inputs) {
    const std::size_t before = loader.faces.size();
    std::error_code ec;
    Status s = Ok{};
    if (fs::is_directory(in, ec)) {
      s = loader.add_folder(in);
    } else if (!fs::is_regular_file(in, ec)) {
      return Error(ErrorKind::kIo, in.string(), "path", "no such file or folder");
    } else if (in.filename().string().ends_with(".dataset.json")) {
      s = loader.add_dataset(in);
    } else if (in.extension() == ".xml") {
      s = loader.add_dlib(in, in.parent_path());
    } else {
      return invalid(in.string(), "path", "expected a folder, a dlib .xml or a .dataset.json");
    }
    if (!s) return s.error();
    if (loader.faces.size() == before) {
      return invalid(in.string(), "faces", "no annotated face found (images need a .pts or .avateer.json beside them)");
    }
  }
  return std::move(loader.faces);
}

Result<std::vector<TrainingSample>> read_samples(const std::vector<LabelledFace>& faces) {
  std::vector<TrainingSample> out;
  out.reserve(faces.size());
  for (const LabelledFace& f : faces) {
    cv::Mat m = cv::imread(f.image.string(), cv::IMREAD_COLOR);
    if (m.empty()) return Error(ErrorKind::kIo, f.image.string(), "image", "cannot be read or decoded");
    out.push_back(TrainingSample{std::move(m), f.shape});
  }
  return out;
}

}  // namespace avateer::trainer
