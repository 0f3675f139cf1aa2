// avateer/data_schema/annotation.h — one image's annotation, <image stem>.avateer.json.
//
// Written by the annotator (and by imports and flips), read by the trainer. It holds every face in
// the image with its N landmarks (N = the template's vertex count: landmark i is template vertex i)
// and everything needed to reopen the face exactly as it was edited: pose, camera, blendshape
// weights and per-vertex offsets. Schema: data-schema/schemas/annotation.schema.json; prose:
// data-schema/docs/annotation.md.
//
// Conventions: landmarks in pixels of the image, x right, y down, 0-BASED pixel centres. Offsets in
// template units and template axes (pose.h). The flip of an annotation is written as
// <stem>_flip.avateer.json (see flipped_annotation_path).
//
//   Result<Annotation> a = read_annotation("photo.avateer.json");
//   for (const AnnotatedFace& f : a->faces) use(f.landmarks);   // N x 2
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/pose.h"
#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::string_view kAnnotationFormat = "avateer.annotation";
inline constexpr int kAnnotationVersion = 1;
inline constexpr std::size_t kMaxFacesPerImage = 1000;

struct ImageRef {
  std::string path;  // as given: relative to the annotation file's folder, or absolute
  int width = 0;     // pixels, 1 .. 1<<20
  int height = 0;
  std::string sha256;  // of the image file's bytes, 64 lowercase hex digits
  bool operator==(const ImageRef&) const = default;
};

struct TemplateRef {
  std::string id;        // names.h id rule; "ibug68" for plain 68-point imports
  int vertex_count = 0;  // N
  bool operator==(const TemplateRef&) const = default;
};

enum class AnnotationOrigin { kHuman, kAutoFit, kImport };
const char* to_string(AnnotationOrigin o);

struct VertexOffset {
  int vertex = 0;                                   // 0 .. N-1, unique within a face
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();  // template units and axes
  bool operator==(const VertexOffset& o) const { return vertex == o.vertex && delta == o.delta; }
};

struct FlipSource {
  std::string annotation;  // the annotation file this face was mirrored from (as written)
  int face = 0;            // its index in that file's faces[]
  bool operator==(const FlipSource&) const = default;
};

struct AnnotatedFace {
  Eigen::MatrixX2d landmarks;  // N x 2, pixels, 0-based
  std::vector<bool> visible;   // N entries
  Pose pose;
  Camera camera;
  std::map<std::string, double> weights;  // blendshape name -> weight
  std::vector<VertexOffset> offsets;      // direct vertex edits, sorted by vertex
  std::optional<FlipSource> flipped_from;
  AnnotationOrigin origin = AnnotationOrigin::kHuman;
  double edit_seconds = 0;  // seconds of human editing, >= 0

  bool operator==(const AnnotatedFace& o) const;
};

struct Annotation {
  ImageRef image;
  TemplateRef template_ref;
  std::vector<AnnotatedFace> faces;
  bool operator==(const Annotation&) const = default;
};

// Checks every rule of docs/annotation.md (counts match the template, finite values, unit
// quaternion, positive scale and focal length, ...).
Status validate(const Annotation& a);

Result<Annotation> parse_annotation(std::string_view json_text, const std::string& source);
Result<Annotation> read_annotation(const std::filesystem::path& path);
Result<std::string> format_annotation(const Annotation& a);
Status write_annotation(const std::filesystem::path& path, const Annotation& a);

// "<folder>/<image stem>.avateer.json": where the annotation of an image lives (folder defaults
// to the image's own).
std::filesystem::path annotation_path_for_image(const std::filesystem::path& image,
                                                const std::optional<std::filesystem::path>& folder = std::nullopt);
// "<stem>_flip.<ext>" for an image, "<stem>_flip.avateer.json" for an annotation.
std::filesystem::path flipped_image_path(const std::filesystem::path& image);
std::filesystem::path flipped_annotation_path(const std::filesystem::path& annotation);

}  // namespace avateer::schema
