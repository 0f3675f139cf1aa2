#include "avateer/data_schema/annotation.h"

#include <set>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/names.h"
#include "json_in.h"
#include "pose_json.h"

namespace avateer::schema {
namespace {

using detail::JsonIn;
using nlohmann::ordered_json;

constexpr std::string_view kOrigins[] = {"human", "auto-fit", "import"};
constexpr double kMaxCoordinate = 1e6;  // pixels; landmarks may lie outside the image, not this far
constexpr int kMaxImageSide = 1 << 20;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "", field, what); }

}  // namespace

const char* to_string(AnnotationOrigin o) { return kOrigins[static_cast<int>(o)].data(); }

bool AnnotatedFace::operator==(const AnnotatedFace& o) const {
  return landmarks.rows() == o.landmarks.rows() && landmarks == o.landmarks && visible == o.visible && pose == o.pose && camera == o.camera &&
         weights == o.weights && offsets == o.offsets && flipped_from == o.flipped_from && origin == o.origin && edit_seconds == o.edit_seconds;
}

Status validate(const Annotation& a) {
  if (a.image.path.empty()) return invalid("image.path", "empty");
  if (a.image.width < 1 || a.image.width > kMaxImageSide)
    return invalid("image.width", "expected 1.." + std::to_string(kMaxImageSide) + ", found " + std::to_string(a.image.width));
  if (a.image.height < 1 || a.image.height > kMaxImageSide)
    return invalid("image.height", "expected 1.." + std::to_string(kMaxImageSide) + ", found " + std::to_string(a.image.height));
  if (!is_sha256_hex(a.image.sha256)) return invalid("image.sha256", "expected 64 lowercase hex digits");
  if (!is_valid_id(a.template_ref.id)) return invalid("template.id", "\"" + a.template_ref.id + "\" is not a valid id");
  const int n = a.template_ref.vertex_count;
  if (n < 1 || n > 1000000) return invalid("template.vertex_count", "expected 1..1000000, found " + std::to_string(n));
  if (a.faces.size() > kMaxFacesPerImage)
    return Error(ErrorKind::kTooLarge, "", "faces", "more than " + std::to_string(kMaxFacesPerImage) + " faces");
  for (std::size_t k = 0; k < a.faces.size(); ++k) {
    const AnnotatedFace& f = a.faces[k];
    const std::string p = "faces[" + std::to_string(k) + "]";
    if (f.landmarks.rows() != n)
      return invalid(p + ".landmarks",
                     "expected " + std::to_string(n) + " landmarks (template.vertex_count), found " + std::to_string(f.landmarks.rows()));
    if (f.visible.size() != static_cast<std::size_t>(n))
      return invalid(p + ".landmarks", "expected " + std::to_string(n) + " visibility flags, found " + std::to_string(f.visible.size()));
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < 2; ++c) {
        const double v = f.landmarks(i, c);
        if (!std::isfinite(v) || std::abs(v) > kMaxCoordinate) {
          return invalid(p + ".landmarks[" + std::to_string(i) + "][" + std::to_string(c) + "]", "expected a finite pixel coordinate within 1e6");
        }
      }
    }
    if (Status s = detail::validate_pose(f.pose, p + ".pose"); !s) return s;
    if (Status s = detail::validate_camera(f.camera, p + ".camera"); !s) return s;
    for (const auto& [name, w] : f.weights) {
      if (!is_valid_blendshape_name(name)) return invalid(p + ".weights." + name, "not a valid blendshape name");
      if (!std::isfinite(w) || std::abs(w) > 100) return invalid(p + ".weights." + name, "expected a finite weight within [-100, 100]");
    }
    int previous = -1;
    for (std::size_t o = 0; o < f.offsets.size(); ++o) {
      const VertexOffset& off = f.offsets[o];
      const std::string fo = p + ".offsets[" + std::to_string(o) + "]";
      if (off.vertex < 0 || off.vertex >= n) return invalid(fo, "vertex " + std::to_string(off.vertex) + " is outside 0.." + std::to_string(n - 1));
      if (off.vertex <= previous) return invalid(fo, "offsets must be sorted by vertex, each vertex once");
      previous = off.vertex;
      if (!off.delta.allFinite()) return invalid(fo, "offset is not finite");
    }
    if (f.flipped_from) {
      if (f.flipped_from->annotation.empty()) return invalid(p + ".flipped_from.annotation", "empty");
      if (f.flipped_from->face < 0 || f.flipped_from->face >= static_cast<int>(kMaxFacesPerImage))
        return invalid(p + ".flipped_from.face", "out of range");
    }
    if (!std::isfinite(f.edit_seconds) || f.edit_seconds < 0) return invalid(p + ".edit_seconds", "expected a finite number >= 0");
  }
  return Ok{};
}

Result<Annotation> parse_annotation(std::string_view text, const std::string& source) {
  auto parsed = detail::read_json<Annotation>(text, source, [](const JsonIn& in) {
    in.expect_format(kAnnotationFormat, kAnnotationVersion);
    in.object({"format", "version", "image", "template", "faces"});
    Annotation a;
    const JsonIn im = in["image"];
    im.object({"path", "width", "height", "sha256"});
    a.image.path = im["path"].string(4096);
    a.image.width = static_cast<int>(im["width"].integer(1, kMaxImageSide));
    a.image.height = static_cast<int>(im["height"].integer(1, kMaxImageSide));
    a.image.sha256 = im["sha256"].string(64);
    const JsonIn t = in["template"];
    t.object({"id", "vertex_count"});
    a.template_ref.id = t["id"].string(64);
    const int n = static_cast<int>(t["vertex_count"].integer(1, 1000000));
    a.template_ref.vertex_count = n;
    const JsonIn faces = in["faces"];
    const std::size_t nf = faces.array(0, kMaxFacesPerImage);
    for (std::size_t k = 0; k < nf; ++k) {
      const JsonIn fj = faces.at(k);
      fj.object({"landmarks", "pose", "camera", "weights", "offsets", "flipped_from", "origin", "edit_seconds"});
      AnnotatedFace f;
      const JsonIn lm = fj["landmarks"];
      lm.array(static_cast<std::size_t>(n), static_cast<std::size_t>(n));
      f.landmarks.resize(n, 2);
      f.visible.resize(n);
      for (int i = 0; i < n; ++i) {
        const JsonIn e = lm.at(i);
        e.array(3, 3);
        f.landmarks(i, 0) = e.at(0).number(-kMaxCoordinate, kMaxCoordinate);
        f.landmarks(i, 1) = e.at(1).number(-kMaxCoordinate, kMaxCoordinate);
        f.visible[i] = e.at(2).integer(0, 1) == 1;
      }
      f.pose = detail::read_pose(fj["pose"]);
      f.camera = detail::read_camera(fj["camera"]);
      if (auto w = fj.optional("weights")) {
        w->any_object();
        if (w->raw().size() > 4096) w->fail("more than 4096 weights", ErrorKind::kTooLarge);
        for (const auto& [name, value] : w->raw().items()) f.weights[name] = (*w)[name].number(-100, 100);
      }
      if (auto offs = fj.optional("offsets")) {
        const std::size_t no = offs->array(0, static_cast<std::size_t>(n));
        for (std::size_t o = 0; o < no; ++o) {
          const JsonIn e = offs->at(o);
          e.array(4, 4);
          VertexOffset v;
          v.vertex = static_cast<int>(e.at(0).integer(0, n - 1));
          v.delta = {e.at(1).number(), e.at(2).number(), e.at(3).number()};
          f.offsets.push_back(v);
        }
      }
      if (auto fl = fj.optional("flipped_from")) {
        fl->object({"annotation", "face"});
        f.flipped_from = FlipSource{(*fl)["annotation"].string(4096), static_cast<int>((*fl)["face"].integer(0, kMaxFacesPerImage - 1))};
      }
      f.origin = static_cast<AnnotationOrigin>(fj["origin"].choice({kOrigins[0], kOrigins[1], kOrigins[2]}));
      f.edit_seconds = fj["edit_seconds"].number(0);
      a.faces.push_back(std::move(f));
    }
    return a;
  });
  if (!parsed) return parsed;
  if (Status s = validate(parsed.value()); !s) return s.error().with_source(source);
  return parsed;
}

Result<Annotation> read_annotation(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxTextFileBytes);
  if (!text) return text.error();
  return parse_annotation(text.value(), path.string());
}

Result<std::string> format_annotation(const Annotation& a) {
  if (Status s = validate(a); !s) return s.error();
  ordered_json j;
  j["format"] = kAnnotationFormat;
  j["version"] = kAnnotationVersion;
  j["image"] = {{"path", a.image.path}, {"width", a.image.width}, {"height", a.image.height}, {"sha256", a.image.sha256}};
  j["template"] = {{"id", a.template_ref.id}, {"vertex_count", a.template_ref.vertex_count}};
  ordered_json faces = ordered_json::array();
  for (const AnnotatedFace& f : a.faces) {
    ordered_json fj;
    ordered_json lm = ordered_json::array();
    for (Eigen::Index i = 0; i < f.landmarks.rows(); ++i) lm.push_back({f.landmarks(i, 0), f.landmarks(i, 1), f.visible[i] ? 1 : 0});
    fj["landmarks"] = lm;
    fj["pose"] = detail::write_pose(f.pose);
    fj["camera"] = detail::write_camera(f.camera);
    ordered_json w = ordered_json::object();
    for (const auto& [name, value] : f.weights) w[name] = value;
    fj["weights"] = w;
    ordered_json offs = ordered_json::array();
    for (const VertexOffset& o : f.offsets) offs.push_back({o.vertex, o.delta.x(), o.delta.y(), o.delta.z()});
    fj["offsets"] = offs;
    if (f.flipped_from) fj["flipped_from"] = {{"annotation", f.flipped_from->annotation}, {"face", f.flipped_from->face}};
    fj["origin"] = to_string(f.origin);
    fj["edit_seconds"] = f.edit_seconds;
    faces.push_back(fj);
  }
  j["faces"] = faces;
  return j.dump(1) + "\n";
}

Status write_annotation(const std::filesystem::path& path, const Annotation& a) {
  auto text = format_annotation(a);
  if (!text) return text.error().with_source(path.string());
  return write_file_atomic(path, text.value());
}

std::filesystem::path annotation_path_for_image(const std::filesystem::path& image, const std::optional<std::filesystem::path>& folder) {
  const std::filesystem::path dir = folder ? *folder : image.parent_path();
  return dir / (image.stem().string() + ".avateer.json");
}

std::filesystem::path flipped_image_path(const std::filesystem::path& image) {
  return image.parent_path() / (image.stem().string() + "_flip" + image.extension().string());
}

std::filesystem::path flipped_annotation_path(const std::filesystem::path& annotation) {
  std::string name = annotation.filename().string();
  constexpr std::string_view kSuffix = ".avateer.json";
  if (name.size() > kSuffix.size() && name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0) {
    name = name.substr(0, name.size() - kSuffix.size());
  } else {
    name = annotation.stem().string();
  }
  return annotation.parent_path() / (name + "_flip.avateer.json");
}

}  // namespace avateer::schema
