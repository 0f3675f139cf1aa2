// load_labelled_data, load_labelled_faces, assign_face_folds and read_samples (training_data.h).
#include "avateer/trainer/training_data.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "avateer/blendshapes/densify.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/dataset.h"
#include "avateer/data_schema/dlib_xml.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/folds.h"

namespace fs = std::filesystem;

namespace avateer::trainer {
namespace {

constexpr const char* kAnnotationSuffix = ".avateer.json";

Error invalid(const std::string& source, const std::string& field, const std::string& what) {
  return Error(ErrorKind::kInvalid, source, field, what);
}

bool is_annotation_file(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.size() > std::string_view(kAnnotationSuffix).size() && n.ends_with(kAnnotationSuffix);
}

// "<stem>" of "<stem>.avateer.json".
std::string annotation_stem(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.substr(0, n.size() - std::string_view(kAnnotationSuffix).size());
}

// A dlib XML file: its first element (after the declaration and comments) is <dataset>.
bool looks_like_dlib_xml(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string head(512, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find("<dataset") != std::string::npos;
}

// The name of `image` relative to `root` ('/' separators); an image outside the root (an
// annotation written elsewhere names its photo by a relative path) is named by the annotation's
// folder and the image's file name.
std::string name_in(const fs::path& image, const fs::path& root, const fs::path& annotation) {
  const fs::path rel = image.lexically_normal().lexically_relative(root.lexically_normal());
  if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  const fs::path folder = annotation.parent_path().lexically_normal().lexically_relative(root.lexically_normal());
  return ((folder.empty() || folder == ".") ? image.filename() : folder / image.filename()).generic_string();
}

class Loader {
 public:
  explicit Loader(const DataOptions& o) : options_(o) {}

  std::vector<LabelledFace> faces;
  std::vector<Error> problems;

  // One face with 68 points (a .pts or a dlib box) on an image of `size`: used as is, or densified.
  void add_68(LabelledFace f, const cv::Size& size) {
    if (options_.template_) {
      auto fitted = face::densify_68(*options_.template_, f.truth68, size.width, size.height);
      if (!fitted) {
        problems.push_back(Error(fitted.error().kind(), f.annotation.string(), fitted.error().field(), fitted.error().what()));
        return;
      }
      f.shape = fitted->face.landmarks;
      f.densified = true;
      f.densify_rms_px = fitted->fit_rms_px;
    }
    faces.push_back(std::move(f));
  }

  // The image decoded (every face's image is, once): its size, or a problem naming it.
  std::optional<cv::Size> image_size(const fs::path& image) {
    std::error_code ec;
    if (!fs::is_regular_file(image, ec)) {
      problems.push_back(Error(ErrorKind::kIo, image.string(), "image", "no such file"));
      return std::nullopt;
    }
    // As read_samples and the annotator decode it (colour, EXIF orientation applied): the same size.
    const cv::Mat m = cv::imread(image.string(), cv::IMREAD_COLOR);
    if (m.empty()) {
      problems.push_back(Error(ErrorKind::kIo, image.string(), "image", "cannot be read or decoded"));
      return std::nullopt;
    }
    return m.size();
  }

  void add_pts(const fs::path& image, const fs::path& pts, const std::string& group, const std::string& name) {
    auto p = schema::read_pts(pts);
    if (!p) {
      problems.push_back(p.error());
      return;
    }
    if (p->rows() != 68) {
      problems.push_back(invalid(pts.string(), "n_points", "expected the 68-point iBUG scheme, found " + std::to_string(p->rows())));
      return;
    }
    const auto size = image_size(image);
    if (!size) return;
    add_68(LabelledFace{image, pts, 0, group, *p, *p, false, 0, name, {}}, *size);
  }

  // Every face of the annotation, or only face `only` (a dataset item's). `image` is the dataset
  // item's image, or empty: the annotation's image.path from its folder. `root` names the faces.
  void add_annotation(const fs::path& json, const fs::path& root, fs::path image, std::string group, std::optional<int> only = std::nullopt) {
    auto a = schema::read_annotation(json);
    if (!a) {
      problems.push_back(a.error());
      return;
    }
    if (image.empty()) image = json.parent_path() / a->image.path;
    const std::string name = name_in(image, root, json);
    if (group.empty()) group = fold_group_of(name);
    fs::path mirror_by_name;  // <stem>_flip.avateer.json beside <stem>.avateer.json
    if (const std::string stem = annotation_stem(json); stem.size() > 5 && stem.ends_with("_flip")) {
      const auto original = image_of_annotation_.find(json.parent_path() / (stem.substr(0, stem.size() - 5) + kAnnotationSuffix));
      if (original != image_of_annotation_.end()) mirror_by_name = original->second;
    }
    const face::FaceTemplate* t = options_.template_;
    const bool sparse = a->template_ref.id == "ibug68";
    if (!sparse) {
      if (!t) {
        problems.push_back(
            invalid(json.string(), "template.id", "a dense annotation of template \"" + a->template_ref.id + "\": give --template to train on it"));
        return;
      }
      if (a->template_ref.id != t->manifest.id || a->template_ref.vertex_count != t->vertex_count()) {
        problems.push_back(invalid(json.string(), "template",
                                   "annotated with \"" + a->template_ref.id + "\" (" + std::to_string(a->template_ref.vertex_count) +
                                       " vertices), but the template is \"" + t->manifest.id + "\" (" + std::to_string(t->vertex_count()) + ")"));
        return;
      }
      if (t->manifest.ibug68.size() != 68) {
        problems.push_back(invalid(t->manifest.id, "ibug68", "the template has no 68-point map"));
        return;
      }
    }
    const auto size = image_size(image);
    if (!size) return;
    image_of_annotation_[json] = image;
    for (std::size_t k = 0; k < a->faces.size(); ++k) {
      if (only && static_cast<int>(k) != *only) continue;
      const schema::AnnotatedFace& af = a->faces[k];
      const int face = static_cast<int>(k);
      fs::path mirror_of = mirror_by_name;  // the face's own record of its original first
      if (af.flipped_from) {
        const auto original = image_of_annotation_.find(json.parent_path() / af.flipped_from->annotation);
        if (original != image_of_annotation_.end()) mirror_of = original->second;
      }
      if (sparse) {
        if (af.landmarks.rows() != 68) {
          problems.push_back(invalid(json.string(), "faces[" + std::to_string(k) + "].landmarks",
                                     "expected 68 points, found " + std::to_string(af.landmarks.rows())));
          continue;
        }
        add_68(LabelledFace{image, json, face, group, af.landmarks, af.landmarks, false, 0, name, mirror_of}, *size);
        continue;
      }
      Eigen::MatrixX2d truth(68, 2);
      for (int i = 0; i < 68; ++i) truth.row(i) = af.landmarks.row(t->manifest.ibug68[static_cast<std::size_t>(i)]);
      faces.push_back(LabelledFace{image, json, face, group, af.landmarks, truth, false, 0, name, mirror_of});
    }
  }

  void add_dlib(const fs::path& xml, const fs::path& root) {
    auto d = schema::read_dlib_xml(xml);
    if (!d) {
      problems.push_back(d.error());
      return;
    }
    for (std::size_t i = 0; i < d->images.size(); ++i) {
      const fs::path image = xml.parent_path() / d->images[i].file;
      const std::string name = name_in(image, root, xml);
      const std::string group = fold_group_of(name);
      std::optional<cv::Size> size;
      for (std::size_t b = 0; b < d->images[i].boxes.size(); ++b) {
        auto pts = schema::parts_as_points(d->images[i].boxes[b], 68);
        if (!pts) {
          problems.push_back(invalid(xml.string(), "images[" + std::to_string(i) + "].boxes[" + std::to_string(b) + "]", pts.error().what()));
          continue;
        }
        if (!size && !(size = image_size(image))) break;
        add_68(LabelledFace{image, xml, static_cast<int>(b), group, *pts, *pts, false, 0, name, {}}, *size);
      }
    }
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
      const std::size_t before = faces.size() + problems.size();
      if (f.extension() == ".xml" && looks_like_dlib_xml(f)) {
        add_dlib(f, root);
      } else if (is_annotation_file(f)) {
        add_annotation(f, root, {}, {});
      } else if (schema::is_image_path(f)) {
        fs::path pts = f;
        pts.replace_extension(".pts");
        if (!present.count(schema::annotation_path_for_image(f)) && present.count(pts)) {
          const std::string name = name_in(f, root, pts);
          add_pts(f, pts, fold_group_of(name), name);
        }
      }
      if (options_.progress && faces.size() + problems.size() != before) options_.progress(static_cast<int>(faces.size()), -1);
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
        add_pts(image, annotation, it.group, fs::path(it.image).generic_string());
      } else {
        add_annotation(annotation, dir, image, it.group, it.face);
      }
      if (options_.progress) options_.progress(static_cast<int>(faces.size()), -1);
    }
    return Ok{};
  }

 private:
  const DataOptions& options_;
  std::map<fs::path, fs::path> image_of_annotation_;  // the annotations read: their images (for mirror_of)
};

// "N problems; the first: ..." for an error message.
std::string first_problems(const std::vector<Error>& problems, std::size_t from) {
  const std::size_t n = problems.size() - from;
  if (n == 0) return "";
  std::string s = "; " + std::to_string(n) + (n == 1 ? " problem: " : " problems, the first: ");
  for (std::size_t i = from; i < problems.size() && i < from + 3; ++i) s += (i > from ? " | " : "") + problems[i].message();
  return s;
}

}  // namespace

Result<LabelledData> load_labelled_data(const std::vector<fs::path>& inputs, const DataOptions& options) {
  if (inputs.empty()) return invalid("training data", "inputs", "no folder, XML or dataset given");
  Loader loader(options);
  for (const fs::path& in : inputs) {
    const std::size_t before = loader.faces.size(), problems_before = loader.problems.size();
    std::error_code ec;
    Status s = Ok{};
    if (fs::is_directory(in, ec)) {
      s = loader.add_folder(in);
    } else if (!fs::is_regular_file(in, ec)) {
      return Error(ErrorKind::kIo, in.string(), "path", "no such file or folder");
    } else if (in.filename().string().ends_with(".dataset.json")) {
      s = loader.add_dataset(in);
    } else if (in.extension() == ".xml") {
      loader.add_dlib(in, in.parent_path());
    } else {
      return invalid(in.string(), "path", "expected a folder, a dlib .xml or a .dataset.json");
    }
    if (!s) return s.error();
    if (loader.faces.size() == before) {
      return invalid(in.string(), "faces",
                     "no annotated face found (images need a .pts or .avateer.json beside them)" + first_problems(loader.problems, problems_before));
    }
  }
  return LabelledData{std::move(loader.faces), std::move(loader.problems)};
}

Result<std::vector<LabelledFace>> load_labelled_faces(const std::vector<fs::path>& inputs, const DataOptions& options) {
  auto d = load_labelled_data(inputs, options);
  if (!d) return d.error();
  if (!d->problems.empty()) {
    const Error& e = d->problems.front();
    const std::size_t n = d->problems.size();
    return Error(e.kind(), e.source(), e.field(), e.what() + (n > 1 ? " (and " + std::to_string(n - 1) + " more problems)" : ""));
  }
  return std::move(d->faces);
}

Result<FoldPlan> assign_face_folds(const std::vector<LabelledFace>& faces, int k, std::uint64_t seed) {
  std::vector<FoldItem> items;
  items.reserve(faces.size());
  for (const LabelledFace& f : faces) items.push_back({f.image, f.mirror_of, f.name.empty() ? f.image.generic_string() : f.name, f.group});
  return assign_dataset_folds(items, k, seed);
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
