// The annotator window (app.h): the frame loop, the photo list, opening, auto-fitting, saving and
// flipping photos, and the script player.
#include "gui_app.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <unordered_set>

#include "avateer/annotator/flip_folder.h"
#include "avateer/annotator/photo_folder.h"
#include "avateer/data_schema/dataset.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/names.h"

namespace avateer::annotator {
namespace fs = std::filesystem;

namespace gui {
namespace {

Result<std::vector<Photo>> list_photos(const fs::path& input) {
  std::vector<Photo> out;
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    auto scanned = scan_photo_folder(input);
    if (!scanned) return scanned.error();
    for (const PhotoEntry& e : *scanned) out.push_back({e.image});
    return out;
  }
  auto d = schema::read_dataset(input);
  if (!d) return d.error();
  std::unordered_set<std::string> seen;
  for (const schema::DatasetItem& item : d->items) {
    const fs::path image = (input.parent_path() / item.image).lexically_normal();
    if (seen.insert(image.string()).second) out.push_back({image});
  }
  return out;
}

}  // namespace

Status save_screenshot(render::Device& device, const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".jpg" && ext != ".jpeg") return device.save_png(path);
  auto pixels = device.read_pixels(render::PixelFormat::kBgr);
  if (!pixels) return pixels.error();
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".jpg", *pixels, bytes, {cv::IMWRITE_JPEG_QUALITY, 88})) {
    return Error(ErrorKind::kIo, path.string(), "", "JPEG encoding failed");
  }
  return schema::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

const char* to_string(PhotoStatus s) {
  switch (s) {
    case PhotoStatus::kTodo: return "todo";
    case PhotoStatus::kAutoFitted: return "auto-fitted";
    case PhotoStatus::kEdited: return "edited";
    case PhotoStatus::kFlipped: return "flipped";
  }
  return "?";
}

App::App(const face::FaceTemplate& t, const AppOptions& o, render::Device d) : tmpl(t), options(o), device(std::move(d)), overlay(&device) {
  pivot = t.neutral.colwise().mean().transpose();
  shape_groups = shape_controls(t);
  template_width = std::max(t.neutral.col(0).maxCoeff() - t.neutral.col(0).minCoeff(), 1e-9);
}

void App::say(const std::string& message) {
  if (message == status) return;  // a failure repeated every frame is said once
  status = message;
  report.log.push_back(message);
}

void App::refresh_status(int index) {
  Photo& p = photos[static_cast<std::size_t>(index)];
  std::error_code ec;
  const fs::path ann = schema::annotation_path_for_image(p.image);
  if (!fs::exists(ann, ec)) {
    p.status = PhotoStatus::kTodo;
    return;
  }
  if (p.image.stem().string().ends_with("_flip") || fs::exists(schema::flipped_image_path(p.image), ec)) {
    p.status = PhotoStatus::kFlipped;
    return;
  }
  auto a = schema::read_annotation(ann);
  p.status = PhotoStatus::kAutoFitted;
  if (!a) return;
  for (const schema::AnnotatedFace& f : a->faces) {
    if (f.origin == schema::AnnotationOrigin::kHuman || f.edit_seconds > 0) p.status = PhotoStatus::kEdited;
  }
}

const face::PosedFace* App::posed_geometry(int k) {
  if (!session || k < 0 || k >= session->face_count()) return nullptr;
  posed_cache.resize(static_cast<std::size_t>(session->face_count()));
  std::optional<PosedCache>& c = posed_cache[static_cast<std::size_t>(k)];
  const face::FaceState& s = session->face(k).state;
  const bool same = c && c->state.pose == s.pose && c->state.camera == s.camera && c->state.weights == s.weights && c->state.offsets == s.offsets;
  if (!same) {
    auto posed = face::pose_face(tmpl, s);
    if (!posed) {
      c.reset();
      return nullptr;
    }
    c = PosedCache{s, std::move(*posed)};
  }
  return &c->posed;
}

void App::set_active(const FaceEdit& e) {
  if (!session || active_face >= session->face_count()) return;
  if (Status s = session->set_face(active_face, e); !s) say(s.error().message());
}

void App::save_now() {
  if (!session) return;
  if (Status s = session->save(); !s) {
    say("not saved: " + s.error().message());
    return;
  }
  refresh_status(current);
  say("saved " + session->annotation_path().filename().string());
}

void App::open_photo(int index) {
  if (index < 0 || index >= static_cast<int>(photos.size())) return;
  if (session && (session->dirty() || session->edit_time_unsaved())) {  // autosave on every switch
    if (Status s = session->save(); !s) {
      say("not switching: this photo cannot be saved (" + s.error().message() + ")");
      return;
    }
    refresh_status(current);
  }
  drag = {};
  selection.clear();
  hover = -1;
  active_face = 0;
  current = index;
  const fs::path& image = photos[static_cast<std::size_t>(index)].image;
  cv::Mat bgr = cv::imread(image.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) {
    session.reset();
    photo_bgr.release();
    overlay.clear_photo();
    say(image.string() + ": not a readable image");
    return;
  }
  photo_bgr = bgr;
  if (Status s = overlay.set_photo(bgr); !s) say(s.error().message());
  fit_pending = true;
  auto opened = EditSession::open(tmpl, image, options.session);
  if (!opened) {
    session.reset();
    say(opened.error().message());
    return;
  }
  session.emplace(std::move(*opened));
  // One-sided shapes start linked unless the two sides differ (an auto-fit may set them apart).
  unlinked.clear();
  for (int k = 0; k < session->face_count(); ++k) {
    const auto& w = session->face(k).state.weights;
    for (const auto& [name, value] : w) {
      if (schema::blendshape_side(name) != schema::Side::kLeft) continue;
      const auto r = w.find(schema::mirror_blendshape_name(name));
      if (std::abs(value - (r == w.end() ? 0.0 : r->second)) > 1e-9) unlinked.insert(name);
    }
  }
  if (session->recovered()) {
    say(image.filename().string() + ": recovered unsaved edits from " + session->recovery_path().filename().string());
  } else if (!session->recovery_note().empty()) {
    say(session->recovery_note());
  } else {
    say("opened " + image.filename().string());
  }
  if (!session->has_faces() && options.auto_fit) auto_fit_current();
}

void App::auto_fit_current() {
  if (!session || current < 0) return;
  if (!source) {
    auto made = tracker::open_landmark_source(options.model ? options.model->string() : "dlib");
    if (!made) {
      say("no auto-fit: " + made.error().message());
      return;
    }
    source = std::move(*made);
  }
  auto fitted = auto_fit_image(photos[static_cast<std::size_t>(current)].image, tmpl, *source);
  if (!fitted) {
    say("auto-fit failed: " + fitted.error().message());
    return;
  }
  if (fitted->annotation.faces.empty()) {
    say("auto-fit (" + source->name() + ") found no face: use Add face and pose it by hand");
    return;
  }
  if (Status s = session->set_annotation(fitted->annotation); !s) {
    say(s.error().message());
    return;
  }
  active_face = 0;
  save_now();
  say("auto-fitted " + std::to_string(fitted->annotation.faces.size()) + " face(s) with " + source->name());
}

void App::add_face() {
  if (!session || photo_bgr.empty()) return;
  // The template upright in the middle of the photo, 40% of its height, weak perspective.
  schema::Annotation a = session->header();
  if (a.image.width == 0 || a.image.sha256.empty()) {  // a photo with no annotation yet
    auto hash = schema::sha256_file(photos[static_cast<std::size_t>(current)].image);
    if (!hash) {
      say(hash.error().message());
      return;
    }
    a.image.width = photo_bgr.cols;
    a.image.height = photo_bgr.rows;
    a.image.sha256 = *hash;
  }
  for (int k = 0; k < session->face_count(); ++k) {
    auto f = to_annotated_face(tmpl, session->face(k));
    if (f) a.faces.push_back(*f);
  }
  FaceEdit e;
  e.state.camera.model = schema::CameraModel::kWeakPerspective;
  e.state.camera.focal_px = 1.0;
  e.state.camera.principal_px = Eigen::Vector2d((photo_bgr.cols - 1) / 2.0, (photo_bgr.rows - 1) / 2.0);
  const double h = std::max(tmpl.neutral.col(1).maxCoeff() - tmpl.neutral.col(1).minCoeff(), 1e-9);
  e.state.pose.scale = 0.4 * photo_bgr.rows / h;
  e.state.pose.translation = -e.state.pose.scale * pivot;
  auto f = to_annotated_face(tmpl, e);
  if (!f) {
    say(f.error().message());
    return;
  }
  a.faces.push_back(*f);
  if (Status s = session->set_annotation(a); !s) {
    say(s.error().message());
    return;
  }
  active_face = session->face_count() - 1;
  say("added face " + std::to_string(active_face + 1));
}

void App::flip_current() {
  if (!session || !session->has_faces()) {
    say("nothing to flip: the photo has no annotation yet");
    return;
  }
  save_now();
  const fs::path image = photos[static_cast<std::size_t>(current)].image;
  auto o = flip_photo(image, tmpl, /*force=*/true);
  if (!o) {
    say("flip failed: " + o.error().message());
    return;
  }
  if (*o == FlipOutcome::kIsFlip) {
    say(image.filename().string() + " is itself a flip");
    return;
  }
  const fs::path mirrored = schema::flipped_image_path(image);
  if (std::none_of(photos.begin(), photos.end(), [&](const Photo& p) { return p.image == mirrored; })) {
    photos.insert(photos.begin() + current + 1, Photo{mirrored});
    refresh_status(current + 1);
    report.photos = static_cast<int>(photos.size());
  }
  refresh_status(current);
  say("flipped: wrote " + mirrored.filename().string() + " and its annotation");
}

}  // namespace gui

Result<AppReport> run_app(const face::FaceTemplate& t, const AppOptions& options) {
  std::vector<gui::ScriptCommand> script;
  if (options.script) {
    auto text = schema::read_file(*options.script, 1 << 20);
    if (!text) return text.error();
    auto parsed = gui::parse_script(*text, options.script->string());
    if (!parsed) return parsed.error();
    script = std::move(*parsed);
  }
  auto photos = gui::list_photos(options.input);
  if (!photos) return photos.error();
  auto device = render::Device::create({.backend = render::Backend::kGlfwWindow,
                                        .width = options.width,
                                        .height = options.height,
                                        .window_title = "avateer annotator",
                                        .window_visible = options.visible,
                                        .vsync = !options.script});
  if (!device) return device.error();
  gui::App app(t, options, std::move(*device));
  app.photos = std::move(*photos);
  app.script = std::move(script);
  app.report.photos = static_cast<int>(app.photos.size());
  for (int i = 0; i < static_cast<int>(app.photos.size()); ++i) app.refresh_status(i);

  IMGUI_CHECKVERSION();
  ImGuiContext* context = ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini written into the user's folder
  gui::InputQueue::map_keys();
  (void)app.device.make_current();
  ImGui_ImplOpenGL3_Init("#version 330 core");
  gui::connect_window(app.device.native_window(), &app.input);
  auto* window = static_cast<GLFWwindow*>(app.device.native_window());

  if (app.photos.empty()) {
    app.say("no photos in " + options.input.string());
  } else {
    app.open_photo(0);
  }
  const auto t0 = std::chrono::steady_clock::now();
  double last = 0;
  while (!app.device.should_close() && !app.quit) {
    if (app.script.empty() && app.input.empty()) {
      app.device.wait_events(0.25);  // idle without spinning; wakes for autosave
    } else {
      app.device.poll_events();
    }
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    app.clock = now;
    if (!app.script.empty()) app.script_frame(now);
    int ww = 0, wh = 0;
    glfwGetWindowSize(window, &ww, &wh);
    const render::Size fb = app.device.framebuffer_size();
    io.DisplaySize = ImVec2(static_cast<float>(ww), static_cast<float>(wh));
    const float scale = ww > 0 ? static_cast<float>(fb.width) / static_cast<float>(ww) : 1.0f;
    io.DisplayFramebufferScale = ImVec2(scale, scale);
    io.DeltaTime = static_cast<float>(std::max(now - last, 1e-4));
    last = now;
    const bool active = app.input.feed();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
    app.draw_panels();
    app.handle_canvas();
    app.handle_keys();
    ImGui::Render();
    (void)app.device.clear({.color = Eigen::Vector4f(0.16f, 0.16f, 0.18f, 1.0f)});
    if (fb.width > 0 && fb.height > 0 && app.session && app.session->has_faces()) {
      std::vector<gui::OverlayFace> faces;
      for (int k = 0; k < app.session->face_count(); ++k) {
        const face::PosedFace* posed = app.posed_geometry(k);
        if (!posed) continue;
        faces.push_back({&app.session->posed(k), &posed->camera_points, &posed->camera_normals, k == app.active_face});
      }
      app.view.pixel_scale = scale;
      if (Status s = app.overlay.draw(app.view, faces, app.style, app.selection, app.hover, t.triangles); !s) {
        app.say(s.error().message());
      }
    } else if (fb.width > 0 && !app.photo_bgr.empty()) {
      app.view.pixel_scale = scale;
      (void)app.overlay.draw(app.view, {}, app.style, {}, -1, t.triangles);
    }
    (void)app.device.make_current();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (app.screenshot_path) {
      if (Status s = gui::save_screenshot(app.device, *app.screenshot_path); !s) {
        app.say(s.error().message());
      } else {
        app.say("screenshot " + *app.screenshot_path);
      }
      app.screenshot_path.reset();
    }
    (void)app.device.swap_buffers();
    ++app.report.frames;
    if (app.session) {
      const bool was_dirty = app.session->dirty();
      if (Status s = app.session->tick(now, active); !s) app.say("autosave failed: " + s.error().message());
      if (was_dirty && !app.session->dirty()) app.refresh_status(app.current);  // autosaved
    }
  }
  if (app.session && (app.session->dirty() || app.session->edit_time_unsaved())) app.save_now();  // save on quit
  app.report.view_zoom = app.view.zoom;
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(context);
  return app.report;
}

Result<std::size_t> check_script(std::string_view text, const std::string& source) {
  auto parsed = gui::parse_script(text, source);
  if (!parsed) return parsed.error();
  return parsed->size();
}

}  // namespace avateer::annotator
