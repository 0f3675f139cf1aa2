#include "avateer/data_schema/dlib_xml.h"

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "avateer/data_schema/files.h"
#include "text_util.h"

namespace avateer::schema {
namespace {

using detail::excerpt;

Error bad(const std::string& source, const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, source, field, what); }

// A required or optional numeric attribute.
Result<double> number_attr(const pugi::xml_node& node, const char* name, const std::string& source, const std::string& field, bool required,
                           double fallback = 0) {
  const pugi::xml_attribute a = node.attribute(name);
  if (!a) {
    if (required) return bad(source, field + "." + name, "missing attribute");
    return fallback;
  }
  const auto v = detail::parse_finite_double(detail::trim(a.value()));
  if (!v) return bad(source, field + "." + name, "expected a finite number, found " + excerpt(a.value()));
  if (std::abs(*v) > 1e9) return bad(source, field + "." + name, "value " + excerpt(a.value()) + " is out of range (|v| <= 1e9)");
  return *v;
}

int line_of(std::string_view text, std::ptrdiff_t offset) {
  offset = std::clamp<std::ptrdiff_t>(offset, 0, static_cast<std::ptrdiff_t>(text.size()));
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
}

void append_number(std::string& out, double v, bool integer) {
  if (integer) {
    out += std::to_string(static_cast<long long>(std::llround(v)));
  } else {
    out += detail::format_double(v);
  }
}

// Escapes text for an XML attribute or element (quotes included).
std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '\'': out += "&apos;"; break;
      case '"': out += "&quot;"; break;
      case '\n': out += "&#10;"; break;
      case '\r': out += "&#13;"; break;
      case '\t': out += "&#9;"; break;
      default: out.push_back(c);
    }
  }
  return out;
}

}  // namespace

std::size_t DlibDataset::face_count() const {
  std::size_t n = 0;
  for (const DlibImage& im : images) n += im.boxes.size();
  return n;
}

Result<Eigen::MatrixX2d> parts_as_points(const DlibBox& box, int n) {
  Eigen::MatrixX2d points(n, 2);
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (const DlibPart& p : box.parts) {
    const auto index = detail::parse_int(p.name, 0, n - 1);
    if (!index) return bad("", "part " + excerpt(p.name), "expected a part named 0.." + std::to_string(n - 1));
    if (seen[*index]) return bad("", "part " + excerpt(p.name), "appears twice");
    seen[*index] = true;
    points.row(*index) = p.xy.transpose();
  }
  for (int i = 0; i < n; ++i) {
    if (!seen[i]) return bad("", "part " + std::to_string(i), "missing (the box has " + std::to_string(box.parts.size()) + " parts)");
  }
  return points;
}

std::vector<DlibPart> points_as_parts(const Eigen::MatrixX2d& points) {
  std::vector<DlibPart> parts;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    std::string name = std::to_string(i);
    if (name.size() < 2) name = "0" + name;
    parts.push_back({name, points.row(i).transpose()});
  }
  return parts;
}

Result<DlibDataset> parse_dlib_xml(std::string_view text, const std::string& source) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_auto);
  if (!parsed) {
    return Error(ErrorKind::kParse, source, "line " + std::to_string(line_of(text, parsed.offset)),
                 std::string("not well-formed XML: ") + parsed.description());
  }
  const pugi::xml_node root = doc.child("dataset");
  if (!root) return Error(ErrorKind::kParse, source, "dataset", "missing root element <dataset>");

  DlibDataset out;
  out.name = root.child_value("name");
  out.comment = root.child_value("comment");
  const pugi::xml_node images = root.child("images");
  if (!images) return bad(source, "dataset.images", "missing element <images>");
  std::size_t i = 0;
  for (pugi::xml_node im = images.child("image"); im; im = im.next_sibling("image"), ++i) {
    const std::string f = "images[" + std::to_string(i) + "]";
    if (i >= kMaxDlibImages) return Error(ErrorKind::kTooLarge, source, f, "more than " + std::to_string(kMaxDlibImages) + " images");
    DlibImage image;
    const pugi::xml_attribute file = im.attribute("file");
    if (!file || std::string_view(file.value()).empty()) return bad(source, f + ".file", "missing or empty attribute");
    image.file = file.value();
    for (const char* dim : {"width", "height"}) {
      if (im.attribute(dim)) {
        const auto v = detail::parse_int(detail::trim(im.attribute(dim).value()), 1, 1 << 20);
        if (!v) return bad(source, f + "." + dim, "expected an integer from 1 to 1048576, found " + excerpt(im.attribute(dim).value()));
        (std::string_view(dim) == "width" ? image.width : image.height) = static_cast<int>(*v);
      }
    }
    std::size_t b = 0;
    for (pugi::xml_node bx = im.child("box"); bx; bx = bx.next_sibling("box"), ++b) {
      const std::string fb = f + ".box[" + std::to_string(b) + "]";
      if (b >= kMaxDlibBoxesPerImage)
        return Error(ErrorKind::kTooLarge, source, fb, "more than " + std::to_string(kMaxDlibBoxesPerImage) + " boxes in one image");
      DlibBox box;
      auto top = number_attr(bx, "top", source, fb, true);
      auto left = number_attr(bx, "left", source, fb, true);
      auto width = number_attr(bx, "width", source, fb, true);
      auto height = number_attr(bx, "height", source, fb, true);
      for (const auto* r : {&top, &left, &width, &height}) {
        if (!*r) return r->error();
      }
      box.top = *top;
      box.left = *left;
      box.width = *width;
      box.height = *height;
      if (box.width < 0 || box.height < 0) return bad(source, fb, "negative width or height");
      if (const pugi::xml_attribute ig = bx.attribute("ignore")) {
        const std::string_view v = ig.value();
        if (v != "0" && v != "1") return bad(source, fb + ".ignore", "expected 0 or 1, found " + excerpt(v));
        box.ignore = v == "1";
      }
      box.label = bx.child_value("label");
      std::set<std::string> names;
      std::size_t p = 0;
      for (pugi::xml_node pt = bx.child("part"); pt; pt = pt.next_sibling("part"), ++p) {
        const std::string fp = fb + ".part[" + std::to_string(p) + "]";
        if (p >= kMaxDlibPartsPerBox)
          return Error(ErrorKind::kTooLarge, source, fp, "more than " + std::to_string(kMaxDlibPartsPerBox) + " parts in one box");
        DlibPart part;
        const pugi::xml_attribute name = pt.attribute("name");
        if (!name || std::string_view(name.value()).empty()) return bad(source, fp + ".name", "missing or empty attribute");
        part.name = name.value();
        if (!names.insert(part.name).second) return bad(source, fp + ".name", "part " + excerpt(part.name) + " appears twice in this box");
        auto x = number_attr(pt, "x", source, fp, true);
        if (!x) return x.error();
        auto y = number_attr(pt, "y", source, fp, true);
        if (!y) return y.error();
        part.xy = {*x, *y};
        box.parts.push_back(std::move(part));
      }
      image.boxes.push_back(std::move(box));
    }
    out.images.push_back(std::move(image));
  }
  return out;
}

Result<DlibDataset> read_dlib_xml(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxTextFileBytes);
  if (!text) return text.error();
  return parse_dlib_xml(text.value(), path.string());
}

Result<std::string> format_dlib_xml(const DlibDataset& d, const DlibWriteOptions& options) {
  const bool integer = options.integer_coordinates;
  std::string out = "<?xml version='1.0' encoding='UTF-8'?>\n<dataset>\n";
  out += "<name>" + xml_escape(d.name) + "</name>\n";
  out += "<comment>" + xml_escape(d.comment) + "</comment>\n<images>\n";
  for (std::size_t i = 0; i < d.images.size(); ++i) {
    const DlibImage& im = d.images[i];
    const std::string f = "images[" + std::to_string(i) + "]";
    if (im.file.empty()) return bad("", f + ".file", "empty");
    out += "  <image file='" + xml_escape(im.file) + "'";
    if (im.width) out += " width='" + std::to_string(*im.width) + "'";
    if (im.height) out += " height='" + std::to_string(*im.height) + "'";
    out += ">\n";
    for (std::size_t b = 0; b < im.boxes.size(); ++b) {
      const DlibBox& box = im.boxes[b];
      for (double v : {box.top, box.left, box.width, box.height}) {
        if (!std::isfinite(v)) return bad("", f + ".box[" + std::to_string(b) + "]", "non-finite coordinate");
      }
      out += "    <box top='";
      append_number(out, box.top, integer);
      out += "' left='";
      append_number(out, box.left, integer);
      out += "' width='";
      append_number(out, box.width, integer);
      out += "' height='";
      append_number(out, box.height, integer);
      out += "'";
      if (box.ignore) out += " ignore='1'";
      out += ">\n";
      if (!box.label.empty()) out += "      <label>" + xml_escape(box.label) + "</label>\n";
      for (std::size_t p = 0; p < box.parts.size(); ++p) {
        const DlibPart& part = box.parts[p];
        if (!part.xy.allFinite()) {
          return bad("", f + ".box[" + std::to_string(b) + "].part[" + std::to_string(p) + "]", "non-finite coordinate");
        }
        out += "      <part name='" + xml_escape(part.name) + "' x='";
        append_number(out, part.xy.x(), integer);
        out += "' y='";
        append_number(out, part.xy.y(), integer);
        out += "'/>\n";
      }
      out += "    </box>\n";
    }
    out += "  </image>\n";
  }
  out += "</images>\n</dataset>\n";
  return out;
}

Status write_dlib_xml(const std::filesystem::path& path, const DlibDataset& dataset, const DlibWriteOptions& options) {
  auto text = format_dlib_xml(dataset, options);
  if (!text) return text.error().with_source(path.string());
  return write_file_atomic(path, text.value());
}

}  // namespace avateer::schema
