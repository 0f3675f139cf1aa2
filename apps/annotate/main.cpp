// avateer-annotate: the annotator.
//   avateer-annotate DIR|DATASET [--model M] [--template T] [--script FILE] ...
//                                 the window (annotator/app.h; same as `avateer-annotate open`)
// and its headless commands:
//   avateer-annotate import --pts DIR [--out DIR]        .pts beside photos -> .avateer.json
//   avateer-annotate import --dlib FILE.xml --out DIR    a dlib dataset -> .avateer.json per image
//   avateer-annotate export --dlib OUT.xml DIR           every .avateer.json in DIR -> dlib XML
//   avateer-annotate list DIR                            photos and whether each is annotated
//   avateer-annotate auto DIR [--out OUT] [--source pts|dlib|model] [--model M] [--template T] [--force]
//                                 auto-fit every photo: its 68 points (its own .pts by default where
//                                 it has one, else dlib's or model M's), then the template fit
//                                 (blendshapes/densify.h); annotations already there are kept unless
//                                 --force; a bad photo or .pts is reported and counted, the run goes on
//   avateer-annotate flip DIR [--out OUT] [--template T] [--force]  mirrored photos and their annotations
// auto and flip write into OUT when given (image paths relative to OUT), else beside the photos;
// never into the shared data (../shared/data, read-only in CI) or a read-only folder.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "../common/cli.h"
#include "../common/progress.h"
#include "../common/template_arg.h"
#include "avateer/annotator/app.h"
#include "avateer/annotator/auto_fit.h"
#include "avateer/annotator/flip_folder.h"
#include "avateer/annotator/import_export.h"
#include "avateer/annotator/photo_folder.h"
#include "avateer/data_schema/ibug_pts.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

using avateer::apps::fail;

int import_pts_folder(const fs::path& dir, const std::optional<fs::path>& out) {
  auto photos = annotator::scan_photo_folder(dir, out);
  if (!photos) return fail(photos.error());
  int n = 0;
  for (const auto& p : *photos) {
    const fs::path pts = fs::path(p.image).replace_extension(".pts");
    if (!fs::exists(pts)) continue;
    auto a = annotator::import_pts_annotation(p.image, {pts});
    if (!a) return fail(a.error());
    if (out) a->image.path = fs::relative(p.image, *out).generic_string();
    if (Status s = schema::write_annotation(p.annotation, *a); !s) return fail(s.error());
    ++n;
  }
  std::cout << "imported " << n << " annotations from " << dir.string() << "\n";
  return 0;
}

int import_dlib(const fs::path& xml, const fs::path& out) {
  auto d = schema::read_dlib_xml(xml);
  if (!d) return fail(d.error());
  auto as = annotator::import_dlib_annotations(*d, xml.parent_path());
  if (!as) return fail(as.error());
  std::size_t faces = 0;
  for (auto& a : *as) {
    const fs::path image = xml.parent_path() / a.image.path;
    a.image.path = fs::relative(image, out).generic_string();
    if (Status s = schema::write_annotation(schema::annotation_path_for_image(image, out), a); !s) return fail(s.error());
    faces += a.faces.size();
  }
  std::cout << "imported " << as->size() << " images with " << faces << " faces from " << xml.string() << " into " << out.string() << "\n";
  return 0;
}

int export_dlib(const fs::path& dir, const fs::path& out) {
  std::vector<schema::Annotation> all;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 13 && n.substr(n.size() - 13) == ".avateer.json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    auto a = schema::read_annotation(f);
    if (!a) return fail(a.error());
    // dlib resolves image paths against the XML's folder.
    a->image.path = fs::relative(fs::absolute(dir / a->image.path), fs::absolute(out).parent_path()).generic_string();
    all.push_back(std::move(*a));
  }
  const schema::DlibDataset d = annotator::export_dlib(all, "avateer export of " + dir.string());
  if (Status s = schema::write_dlib_xml(out, d); !s) return fail(s.error());
  std::cout << "exported " << all.size() << " images with " << d.face_count() << " faces to " << out.string() << "\n";
  return 0;
}

Result<face::FaceTemplate> load_template(const std::string& path) { return apps::load_template_arg(path.empty() ? "default" : path); }

// The shared data, which the headless commands never write into: $AVATEER_SHARED_DATA, the
// build's ../shared/data, and ../shared/data from the working folder (the repository's root).
std::vector<fs::path> shared_data_roots() {
  std::vector<fs::path> roots = {AVATEER_DEFAULT_SHARED_DATA, "../shared/data"};
  if (const char* env = std::getenv("AVATEER_SHARED_DATA"); env && *env) roots.insert(roots.begin(), env);
  return roots;
}

// Where auto and flip write: `out` (made if needed) or beside the photos, never in the shared data.
Result<std::optional<fs::path>> output_folder(const fs::path& dir, const std::string& out) {
  const fs::path target = out.empty() ? dir : fs::path(out);
  if (Status s = annotator::check_writable_folder(target, shared_data_roots()); !s) return s.error();
  if (out.empty()) return std::optional<fs::path>();
  std::error_code ec;
  fs::create_directories(target, ec);
  if (ec) return Error(ErrorKind::kIo, target.string(), "folder", "cannot be made: " + ec.message());
  return std::optional<fs::path>(target);
}

struct AutoArgs {
  std::string dir, out, source, model, template_path;
  bool force = false;
};

int auto_fit(const AutoArgs& a) {
  if (a.source == "model" && a.model.empty()) return fail(Error(ErrorKind::kInvalid, "auto", "--source", "model needs --model FILE"));
  if (a.source == "dlib" && !a.model.empty()) return fail(Error(ErrorKind::kInvalid, "auto", "--source", "dlib and --model exclude each other"));
  auto t = load_template(a.template_path);
  if (!t) return fail(t.error());
  auto out = output_folder(a.dir, a.out);
  if (!out) return fail(out.error());
  auto photos = annotator::scan_photo_folder(a.dir, *out);
  if (!photos) return fail(photos.error());
  // The detector source, loaded when a photo first needs it.
  std::unique_ptr<annotator::SparseSource> detector;
  auto detector_source = [&]() -> Result<annotator::SparseSource*> {
    if (!detector) {
      auto s = tracker::open_landmark_source(a.model.empty() ? "dlib" : a.model);
      if (!s) return s.error();
      detector = std::move(s).value();
    }
    return detector.get();
  };
  apps::ProgressBar bar("auto-fit (" +
                        (a.source.empty() ? std::string("pts where a .pts is, else ") + (a.model.empty() ? "dlib" : "model") : a.source) + ")");
  int written = 0, kept = 0, faces = 0, from_pts = 0, from_detector = 0;
  std::vector<std::string> problems;
  double fit_seconds = 0, rms_sum = 0, rms_worst = -1;
  std::string worst;
  for (std::size_t k = 0; k < photos->size(); ++k) {
    const annotator::PhotoEntry& p = (*photos)[k];
    bar.update(static_cast<int>(k), static_cast<int>(photos->size()));
    if (p.is_flip) continue;
    if (p.state == annotator::AnnotationState::kPresent && !a.force) {
      ++kept;
      continue;
    }
    const fs::path pts = annotator::pts_path_for_image(p.image);
    std::error_code ec;
    const bool use_pts = a.source == "pts" || (a.source.empty() && fs::exists(pts, ec));
    const auto t0 = std::chrono::steady_clock::now();
    Result<annotator::AutoFitResult> r = Error(ErrorKind::kInvalid, p.image.string(), "", "not fitted");
    if (use_pts) {
      auto points = annotator::read_pts68(pts);
      r = points ? annotator::auto_fit_image_points(p.image, *t, {*points}) : Result<annotator::AutoFitResult>(points.error());
    } else {
      auto source = detector_source();
      if (!source) return fail(source.error());
      r = annotator::auto_fit_image(p.image, *t, **source);
    }
    fit_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r && *out) r->annotation.image.path = fs::relative(p.image, **out).generic_string();
    Status s = r ? schema::write_annotation(p.annotation, r->annotation) : Status(r.error());
    if (!s) {
      problems.push_back(s.error().message());
      std::cerr << "\nproblem: " << problems.back() << "\n";
      continue;
    }
    ++written;
    (use_pts ? from_pts : from_detector) += 1;
    for (const annotator::AutoFitFace& f : r->faces) {
      ++faces;
      rms_sum += f.fit_rms_px;
      if (f.fit_rms_px > rms_worst) {
        rms_worst = f.fit_rms_px;
        worst = p.image.filename().string();
      }
    }
  }
  bar.update(static_cast<int>(photos->size()), static_cast<int>(photos->size()));
  bar.finish();
  std::cout << "auto-fit: " << written << " annotations written (" << faces << " faces; " << from_pts << " from their .pts, " << from_detector
            << " from " << (a.model.empty() ? "dlib" : "the model") << ") into " << (*out ? (*out)->string() : a.dir) << ", " << kept
            << " kept (already annotated; --force refits them), " << problems.size() << " problems\n";
  if (faces > 0) {
    std::printf(
        "auto-fit: %.3f s per face (reading, the sparse points and the template fit); densify_rms_px (the fit's RMS at the 68 "
        "points before the landing): mean %.3f, worst %.3f (%s)\n",
        fit_seconds / faces, rms_sum / faces, rms_worst, worst.c_str());
  }
  if (!problems.empty()) {
    std::cerr << problems.size() << " problem" << (problems.size() == 1 ? "" : "s") << " (photos left without an annotation):\n";
    for (const std::string& m : problems) std::cerr << "  " << m << "\n";
  }
  return problems.empty() ? 0 : 1;
}

// export --pts --out OUTDIR DIR [--all-faces] [--force] and export --dlib-xml --out FILE DIR: the
// 68 correspondence points of each annotation in DIR (dense ones through their template).
int export_68(const fs::path& dir, const fs::path& out, bool pts, bool all_faces, bool force, const std::string& template_path) {
  auto t = load_template(template_path);
  if (!t) return fail(t.error());
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 13 && n.substr(n.size() - 13) == ".avateer.json") files.push_back(e.path());
  }
  if (ec) return fail(Error(ErrorKind::kIo, dir.string(), "folder", ec.message()));
  std::sort(files.begin(), files.end());
  if (pts) {
    fs::create_directories(out, ec);
    if (ec) return fail(Error(ErrorKind::kIo, out.string(), "folder", ec.message()));
  }
  std::vector<schema::Annotation> as68;
  int written = 0, skipped = 0;
  for (const fs::path& f : files) {
    auto a = schema::read_annotation(f);
    if (!a) return fail(a.error());
    std::vector<Eigen::MatrixX2d> faces;
    for (std::size_t k = 0; k < a->faces.size(); ++k) {
      auto p = annotator::points68(*a, k, &*t);
      if (!p) return fail(Error(p.error().kind(), f.string(), p.error().field(), p.error().what()));
      faces.push_back(*p);
    }
    if (faces.empty()) continue;
    if (!pts) {
      schema::Annotation copy = *a;
      copy.template_ref = {"ibug68", 68};
      for (std::size_t k = 0; k < faces.size(); ++k) copy.faces[k].landmarks = faces[k];
      copy.image.path = fs::relative(fs::absolute(dir / a->image.path), fs::absolute(out).parent_path()).generic_string();
      as68.push_back(std::move(copy));
      continue;
    }
    const std::string stem = fs::path(a->image.path).stem().string();
    std::vector<std::pair<fs::path, std::size_t>> targets = {{out / (stem + ".pts"), annotator::largest_face(faces)}};
    if (all_faces) {
      for (std::size_t k = 0; k < faces.size(); ++k) targets.push_back({out / (stem + "_face" + std::to_string(k) + ".pts"), k});
    }
    for (const auto& [path, k] : targets) {
      if (fs::exists(path) && !force) {
        ++skipped;
        continue;
      }
      if (Status s = schema::write_pts(path, faces[k]); !s) return fail(s.error());
      ++written;
    }
  }
  if (!pts) {
    const schema::DlibDataset d = annotator::export_dlib(as68, "avateer export of " + dir.string());
    if (Status s = schema::write_dlib_xml(out, d); !s) return fail(s.error());
    std::cout << "exported " << as68.size() << " images with " << d.face_count() << " faces (68 points each) to " << out.string() << "\n";
    return 0;
  }
  std::cout << "exported " << written << " .pts files to " << out.string()
            << (skipped ? ", " + std::to_string(skipped) + " kept (exist; --force overwrites)" : "") << "\n";
  return 0;
}

int flip_dir(const fs::path& dir, const std::string& out_dir, const std::string& template_path, bool force) {
  auto t = load_template(template_path);
  if (!t) return fail(t.error());
  auto out = output_folder(dir, out_dir);
  if (!out) return fail(out.error());
  auto r = annotator::flip_folder(dir, *t, force, *out);
  if (!r) return fail(r.error());
  std::cout << "flip: " << r->written << " mirrored photos and annotations written" << (*out ? " into " + (*out)->string() : std::string()) << ", "
            << r->existed << " already there (--force rewrites), " << r->unannotated << " photos without an annotation, " << r->problems.size()
            << " problems\n";
  for (const Error& e : r->problems) std::cerr << "problem: " << e.message() << "\n";
  return r->problems.empty() ? 0 : 1;
}

struct WindowArgs {
  std::string input, model, template_path, script;
  int width = 1400, height = 900;
  bool hidden = false, no_auto_fit = false;
  double autosave = 30, recovery = 2;
};

int open_window(const WindowArgs& w) {
  auto t = apps::load_template_arg(w.template_path.empty() ? "default" : w.template_path);
  if (!t) return fail(t.error());
  annotator::AppOptions o;
  o.input = w.input;
  if (!w.model.empty()) o.model = w.model;
  if (!w.script.empty()) o.script = w.script;
  o.width = w.width;
  o.height = w.height;
  o.visible = !w.hidden;
  o.auto_fit = !w.no_auto_fit;
  o.session.autosave_seconds = w.autosave;
  o.session.recovery_seconds = w.recovery;
  auto r = annotator::run_app(*t, o);
  if (!r) {
    std::cerr << r.error().message() << "\n";
    return r.error().kind() == ErrorKind::kUnsupported ? 3 : 1;
  }
  for (const std::string& line : r->log) std::cout << line << "\n";
  for (const std::string& miss : r->failed_expectations) std::cerr << "expectation failed: " << miss << "\n";
  std::cout << r->frames << " frames, " << r->photos << " photos, zoom " << r->view_zoom << "\n";
  return r->failed_expectations.empty() ? 0 : 4;
}

}  // namespace

int main(int argc, char** argv) {
  // `avateer-annotate [options] DIR` is `avateer-annotate open [options] DIR`: when no argument
  // names a command, or the only argument is a folder that happens to be called like one.
  std::vector<std::string> args(argv, argv + argc);
  const std::vector<std::string> commands = {"open", "import", "export", "list", "auto", "flip"};
  auto is_command = [&](const std::string& a) { return std::find(commands.begin(), commands.end(), a) != commands.end(); };
  const bool any_command = std::any_of(args.begin() + 1, args.end(), is_command);
  const bool help = std::any_of(args.begin() + 1, args.end(), [](const std::string& a) { return a == "-h" || a == "--help"; });
  std::error_code ec;
  if ((args.size() > 1 && !any_command && !help) || (args.size() == 2 && is_command(args[1]) && fs::is_directory(args[1], ec))) {
    args.insert(args.begin() + 1, "open");
  }
  std::vector<char*> argv2;
  for (std::string& a : args) argv2.push_back(a.data());
  argc = static_cast<int>(argv2.size());
  argv = argv2.data();

  CLI::App app{"avateer-annotate: annotate photos with the face template: the window (DIR or open DIR) and headless commands"};
  app.require_subcommand(1);
  WindowArgs window;
  auto* op = app.add_subcommand("open", "Open the annotator's window on a folder of photos or a dataset (the default command)");
  op->add_option("input", window.input, "A folder of photos, or an avateer.dataset manifest")->required();
  op->add_option("--model", window.model, "A trained avateer model as the auto-fit's sparse source (default: dlib's 68-point predictor)");
  op->add_option("--template", window.template_path, "The face template (manifest or mesh; default: the embedded default)");
  op->add_option("--script", window.script, "Drive the window with a script of synthetic input (annotator/app.h)");
  op->add_option("--width", window.width, "Window width")->check(CLI::Range(320, 8192));
  op->add_option("--height", window.height, "Window height")->check(CLI::Range(240, 8192));
  op->add_flag("--hidden", window.hidden, "Do not show the window (scripts and tests)");
  op->add_flag("--no-auto-fit", window.no_auto_fit, "Do not auto-fit photos without an annotation when they are opened");
  op->add_option("--autosave", window.autosave, "Seconds between autosaves")->check(CLI::Range(0.05, 3600.0));
  op->add_option("--recovery", window.recovery, "Seconds between recovery snapshots")->check(CLI::Range(0.05, 3600.0));
  std::string pts_dir, dlib_xml, out_dir, export_xml, export_dir, list_dir;
  auto* imp = app.add_subcommand("import", "Make .avateer.json annotations from iBUG .pts or dlib XML");
  auto* o_pts = imp->add_option("--pts", pts_dir, "Folder of photos with .pts beside them");
  auto* o_dlib = imp->add_option("--dlib", dlib_xml, "A dlib imglab XML dataset");
  o_pts->excludes(o_dlib);
  imp->add_option("--out", out_dir, "Folder for the annotations (default: beside the photos; required with --dlib)");
  std::string template_path, flip_dir_path, flip_out;
  bool force = false;
  AutoArgs auto_args;
  auto* exp = app.add_subcommand("export", "Export annotations to a dlib XML dataset");
  std::string export_out;
  bool export_pts_flag = false, export_dlib68 = false, all_faces = false;
  exp->add_option("--dlib", export_xml, "The XML file to write (every landmark of every face)");
  exp->add_flag("--pts", export_pts_flag, "Write OUTDIR/<stem>.pts: the 68 correspondence points of the largest face (1-based iBUG)");
  exp->add_flag("--dlib-xml", export_dlib68, "Write FILE (--out): dlib XML with the 68 points of every face");
  exp->add_option("--out", export_out, "With --pts the folder (made if needed), with --dlib-xml the file");
  exp->add_flag("--all-faces", all_faces, "With --pts: also <stem>_face<k>.pts for every face");
  exp->add_option("--template", template_path, "The template of dense annotations (default: the embedded default)");
  exp->add_flag("--force", force, "With --pts: overwrite existing .pts files");
  exp->add_option("dir", export_dir, "Folder of .avateer.json files")->required();
  auto* lst = app.add_subcommand("list", "List the photos of a folder and their annotation state");
  lst->add_option("dir", list_dir, "Folder of photos")->required();
  auto* au = app.add_subcommand("auto", "Auto-fit the template to every photo of a folder, with no window");
  au->add_option("dir", auto_args.dir, "The folder of photos")->required();
  au->add_option("--out", auto_args.out,
                 "Write the annotations into this folder (made if needed; image paths relative to it), not beside the photos");
  au->add_option(
        "--source", auto_args.source,
        "The 68 sparse points: pts (the photo's own .pts), dlib, or model (--model); default: pts where a photo has a .pts, else dlib or --model")
      ->check(CLI::IsMember({"pts", "dlib", "model"}));
  au->add_option("--model", auto_args.model, "A trained avateer model as the sparse source (default: dlib's 68-point predictor)");
  au->add_option("--template", auto_args.template_path, "The face template (manifest or mesh; default: the embedded default)");
  au->add_flag("--force", auto_args.force, "Refit photos that already have an annotation");
  auto* fl = app.add_subcommand("flip", "Write the mirrored photo and its index-invariant annotation for every annotated photo");
  fl->add_option("dir", flip_dir_path, "The folder of photos")->required();
  fl->add_option("--out", flip_out, "Read the annotations from this folder (auto --out's) and write the mirrored photos and annotations there");
  fl->add_option("--template", template_path, "The annotations' template (default: the embedded default)");
  fl->add_flag("--force", force, "Rewrite mirrored files that already exist");
  CLI11_PARSE(app, argc, argv);

  if (*op) return open_window(window);
  if (*au) return auto_fit(auto_args);
  if (*fl) return flip_dir(flip_dir_path, flip_out, template_path, force);

  if (*imp) {
    if (!out_dir.empty()) fs::create_directories(out_dir);
    if (!pts_dir.empty()) return import_pts_folder(pts_dir, out_dir.empty() ? std::nullopt : std::optional<fs::path>(out_dir));
    if (!dlib_xml.empty()) {
      if (out_dir.empty()) {
        std::cerr << "import --dlib needs --out\n";
        return 2;
      }
      return import_dlib(dlib_xml, out_dir);
    }
    std::cerr << "import needs --pts DIR or --dlib FILE\n";
    return 2;
  }
  if (*exp) {
    if (export_pts_flag || export_dlib68) {
      if (export_out.empty() || (export_pts_flag && export_dlib68)) {
        std::cerr << "export: give one of --pts and --dlib-xml, with --out\n";
        return 2;
      }
      return export_68(export_dir, export_out, export_pts_flag, all_faces, force, template_path);
    }
    if (export_xml.empty()) {
      std::cerr << "export: give --dlib FILE, --pts --out DIR or --dlib-xml --out FILE\n";
      return 2;
    }
    return export_dlib(export_dir, export_xml);
  }
  auto photos = annotator::scan_photo_folder(list_dir);
  if (!photos) return fail(photos.error());
  for (const auto& p : *photos) {
    std::cout << (p.state == annotator::AnnotationState::kPresent ? "annotated  " : "missing    ") << p.image.filename().string()
              << (p.is_flip ? "  (flip)" : "") << "\n";
  }
  return 0;
}
