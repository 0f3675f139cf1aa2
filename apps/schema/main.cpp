// avateer-schema: checks and converts files of every avateer format.
//   avateer-schema check FILE...            validate each file by its kind (from its name/bytes)
//   avateer-schema convert IN OUT            .pts <-> dlib XML (one face), by extension
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>

#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/dataset.h"
#include "avateer/data_schema/dlib_xml.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/data_schema/model_container.h"
#include "avateer/data_schema/template_manifest.h"
#include "avateer/data_schema/wire.h"

namespace fs = std::filesystem;
using namespace avateer;
using namespace avateer::schema;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Validates one file; returns a one-line description of what it holds, or the error.
Result<std::string> check(const fs::path& path) {
  const std::string name = path.filename().string();
  if (ends_with(name, ".pts")) {
    auto p = read_pts(path);
    if (!p) return p.error();
    return "iBUG .pts, " + std::to_string(p->rows()) + " points";
  }
  if (ends_with(name, ".xml")) {
    auto d = read_dlib_xml(path);
    if (!d) return d.error();
    return "dlib XML, " + std::to_string(d->images.size()) + " images, " + std::to_string(d->face_count()) + " faces";
  }
  if (ends_with(name, ".avateer.json")) {
    auto a = read_annotation(path);
    if (!a) return a.error();
    return "annotation, " + std::to_string(a->faces.size()) + " faces of " + std::to_string(a->template_ref.vertex_count) + " landmarks (template " +
           a->template_ref.id + ")";
  }
  if (ends_with(name, ".manifest.json")) {
    auto m = read_template_manifest(path);
    if (!m) return m.error();
    return "template manifest \"" + m->id + "\", " + std::to_string(m->vertex_count) + " vertices, " + std::to_string(m->blendshapes.size()) +
           " blendshapes";
  }
  if (ends_with(name, ".dataset.json")) {
    auto d = read_dataset(path);
    if (!d) return d.error();
    return "dataset \"" + d->name + "\", " + std::to_string(d->items.size()) + " items (" + std::to_string(d->items_in(Split::kTrain).size()) +
           " train, " + std::to_string(d->items_in(Split::kTest).size()) + " test) in " + std::to_string(d->split.size()) + " groups";
  }
  auto bytes = read_file(path, ContainerLimits{}.max_total_bytes);
  if (!bytes) return bytes.error();
  const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size());
  switch (identify_message(b)) {
    case MessageKind::kSkeletonFrame: {
      auto f = decode_skeleton_frame(b, path.string());
      if (!f) return f.error();
      return "SkeletonFrame of " + f->user;
    }
    case MessageKind::kFaceFrame: {
      auto f = decode_face_frame(b, path.string());
      if (!f) return f.error();
      return "FaceFrame of " + f->user + ", " + std::to_string(f->landmarks.rows()) + " landmarks";
    }
    case MessageKind::kTextureFrame: {
      auto f = decode_texture_frame(b, path.string());
      if (!f) return f.error();
      return "TextureFrame of " + f->user;
    }
    case MessageKind::kChannelAnnounce: {
      auto f = decode_channel_announce(b, path.string());
      if (!f) return f.error();
      return "ChannelAnnounce of " + f->user + " in " + f->room;
    }
    case MessageKind::kUnknown: break;
  }
  auto c = decode_container(b, path.string());
  if (!c) return c.error();
  return "model container \"" + c->format + "\" v" + std::to_string(c->format_version) + ", " + std::to_string(c->blocks.size()) + " blocks";
}

int run_check(const std::vector<std::string>& files) {
  int bad = 0;
  for (const std::string& f : files) {
    auto r = check(f);
    if (r) {
      std::cout << "ok     " << f << ": " << *r << "\n";
    } else {
      std::cout << "ERROR  " << r.error().message() << "\n";
      ++bad;
    }
  }
  std::cout << files.size() - bad << " of " << files.size() << " files valid\n";
  return bad == 0 ? 0 : 1;
}

int run_convert(const fs::path& in, const fs::path& out) {
  if (in.extension() == ".pts" && out.extension() == ".xml") {
    auto p = read_pts(in);
    if (!p) {
      std::cerr << p.error().message() << "\n";
      return 1;
    }
    DlibDataset d;
    d.name = "converted from " + in.filename().string();
    DlibImage im;
    im.file = in.stem().string() + ".jpg";
    DlibBox box;
    const Eigen::RowVector2d lo = p->colwise().minCoeff(), hi = p->colwise().maxCoeff();
    box.left = lo.x();
    box.top = lo.y();
    box.width = hi.x() - lo.x() + 1;
    box.height = hi.y() - lo.y() + 1;
    box.parts = points_as_parts(*p);
    im.boxes.push_back(box);
    d.images.push_back(im);
    if (Status s = write_dlib_xml(out, d, {.integer_coordinates = false}); !s) {
      std::cerr << s.error().message() << "\n";
      return 1;
    }
  } else if (in.extension() == ".xml" && out.extension() == ".pts") {
    auto d = read_dlib_xml(in);
    if (!d) {
      std::cerr << d.error().message() << "\n";
      return 1;
    }
    if (d->face_count() != 1) {
      std::cerr << in.string() << ": holds " << d->face_count() << " faces; convert needs exactly one\n";
      return 1;
    }
    for (const auto& im : d->images) {
      for (const auto& b : im.boxes) {
        auto p = parts_as_points(b, static_cast<int>(b.parts.size()));
        if (!p) {
          std::cerr << in.string() << ": " << p.error().message() << "\n";
          return 1;
        }
        if (Status s = write_pts(out, *p); !s) {
          std::cerr << s.error().message() << "\n";
          return 1;
        }
      }
    }
  } else {
    std::cerr << "convert: supported: .pts -> .xml and .xml -> .pts\n";
    return 2;
  }
  std::cout << "wrote " << out.string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-schema: check and convert files of the avateer formats (see data-schema/docs/)"};
  app.require_subcommand(1);
  std::vector<std::string> files;
  auto* check_cmd =
      app.add_subcommand("check", "Validate files: .pts, dlib .xml, .avateer.json, .manifest.json, .dataset.json, wire messages, model containers");
  check_cmd->add_option("files", files, "Files to check")->required();
  std::string in, out;
  auto* convert_cmd = app.add_subcommand("convert", "Convert one face between iBUG .pts and dlib XML");
  convert_cmd->add_option("in", in, "Input file")->required();
  convert_cmd->add_option("out", out, "Output file")->required();
  CLI11_PARSE(app, argc, argv);
  if (*check_cmd) return run_check(files);
  return run_convert(in, out);
}
