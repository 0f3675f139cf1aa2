// avateer/annotator/import_export.h — annotations to and from the public formats.
//
// Imports make an annotation (data-schema/annotation.h) from points a public format gives: iBUG
// .pts beside a photo, or the faces of a dlib imglab XML. The template is "ibug68" (68 vertices:
// the 300-W scheme) unless the point count says otherwise ("points<N>"); origin is `import`, the
// pose is the identity and the camera a pinhole at the image centre (nothing is fitted). Exports
// write the landmarks of an annotation back as .pts (one file per face) or as dlib XML.
//
//   Result<schema::Annotation> a = import_pts_annotation("img.jpg", {"img.pts"});
//   Status s = schema::write_annotation("img.avateer.json", *a);
#pragma once

#include <filesystem>
#include <vector>

#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/dlib_xml.h"

namespace avateer::annotator {

// The template id an import uses for n points: "ibug68" for 68, otherwise "points<n>".
std::string import_template_id(int n);

// One annotation for `image` with one face per .pts file (all with the same point count). The
// image is read for its size and hashed. Errors name the file and the field.
Result<schema::Annotation> import_pts_annotation(const std::filesystem::path& image, const std::vector<std::filesystem::path>& pts_files);

// One annotation per image of a dlib dataset (images resolved against the XML's folder); boxes
// marked ignore are skipped. Every face must have parts named 0..n-1, the same n throughout.
Result<std::vector<schema::Annotation>> import_dlib_annotations(const schema::DlibDataset& dataset, const std::filesystem::path& xml_folder);

// The landmarks of every face, as .pts files "<stem>_face<k>.pts" in `folder`; returns their paths.
Result<std::vector<std::filesystem::path>> export_pts(const schema::Annotation& a, const std::filesystem::path& folder);

// The 68 iBUG points of face `k`: its landmarks for a 68-point annotation (template "ibug68"),
// or the template's manifest.ibug68 vertices for a dense one (t must then be its template: same
// id and vertex count). Fails (kInvalid) naming the field otherwise.
Result<Eigen::MatrixX2d> points68(const schema::Annotation& a, std::size_t k, const face::FaceTemplate* t);
// The index of the face whose 68 points' bounding box is largest (0 when there is one face).
std::size_t largest_face(const std::vector<Eigen::MatrixX2d>& faces68);

// A dlib dataset of the given annotations; each face's box is its landmarks' bounding box.
// Image paths are written as in the annotations.
schema::DlibDataset export_dlib(const std::vector<schema::Annotation>& annotations, const std::string& name);

}  // namespace avateer::annotator
