// avateer/data_schema/dlib_xml.h — dlib's imglab XML datasets (several faces per image).
//
// The format written by dlib's imglab tool and read by its shape_predictor_trainer
// (see docs/dlib-xml.md):
//     <dataset><name/><comment/><images>
//       <image file='a.jpg' width='500' height='375'>
//         <box top='90' left='194' width='37' height='37' [ignore='1']>
//           <label>face</label>                       (optional)
//           <part name='00' x='201' y='107'/> ...    (any number, any names)
//         </box>
//       </image>
//     </images></dataset>
// Coordinates are 0-BASED pixels, as everywhere in avateer (no conversion). dlib itself stores
// integers; this reader also accepts fractional values. `file` is relative to the XML's folder.
//
//   Result<DlibDataset> d = read_dlib_xml("training_with_face_landmarks.xml");
//   for (const DlibImage& im : d->images) for (const DlibBox& b : im.boxes) use(b.parts);
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

inline constexpr std::size_t kMaxDlibImages = 1000000;
inline constexpr std::size_t kMaxDlibBoxesPerImage = 10000;
inline constexpr std::size_t kMaxDlibPartsPerBox = 100000;

struct DlibPart {
  std::string name;          // e.g. "00".."67" for the 68-point scheme; unique within its box
  Eigen::Vector2d xy{0, 0};  // 0-based pixels
  bool operator==(const DlibPart&) const = default;
};

struct DlibBox {
  // Face rectangle in 0-based pixels: columns left .. left+width-1, rows top .. top+height-1.
  double top = 0, left = 0, width = 0, height = 0;
  bool ignore = false;
  std::string label;            // empty when absent
  std::vector<DlibPart> parts;  // in file order
  bool operator==(const DlibBox&) const = default;
};

struct DlibImage {
  std::string file;                  // as written in the XML (relative to the XML's folder)
  std::optional<int> width, height;  // present in files written by recent dlib versions
  std::vector<DlibBox> boxes;
  bool operator==(const DlibImage&) const = default;
};

struct DlibDataset {
  std::string name, comment;
  std::vector<DlibImage> images;
  bool operator==(const DlibDataset&) const = default;

  std::size_t face_count() const;
};

// The points of a box whose parts are named "0".."n-1" (with or without leading zeros, as dlib's
// "00".."67"), as an n x 2 matrix. Fails (kInvalid) when a part is missing, duplicated, or named
// outside 0..n-1.
Result<Eigen::MatrixX2d> parts_as_points(const DlibBox& box, int n);

// Parts named with two digits ("00", "01", ...), as dlib's 68-point tools expect.
std::vector<DlibPart> points_as_parts(const Eigen::MatrixX2d& points);

// Parses XML text. `source` names the input in errors.
Result<DlibDataset> parse_dlib_xml(std::string_view text, const std::string& source);
Result<DlibDataset> read_dlib_xml(const std::filesystem::path& path);

struct DlibWriteOptions {
  // dlib's own loader reads only integers; true rounds every coordinate to the nearest integer
  // (lossy). false writes the shortest exact decimal (avateer reads it back exactly; dlib does not).
  bool integer_coordinates = true;
};

Result<std::string> format_dlib_xml(const DlibDataset& dataset, const DlibWriteOptions& options = {});
Status write_dlib_xml(const std::filesystem::path& path, const DlibDataset& dataset, const DlibWriteOptions& options = {});

}  // namespace avateer::schema
