// The Device front end, part 2: clearing, drawing, readback, the frame loop and introspection.
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string_view>

#include "avateer/data_schema/files.h"
#include "avateer/render/device.h"
#include "device_state.h"

namespace avateer::render {
namespace {

constexpr float kMinPointSize = 1.0f;
constexpr float kMaxPointSize = 64.0f;

std::string to_string(const Viewport& v) {
  return "(x " + std::to_string(v.x) + ", y " + std::to_string(v.y) + ", " + std::to_string(v.width) + " x " + std::to_string(v.height) + ")";
}

// The viewport in pixels: the whole framebuffer when width or height is 0.
Viewport resolve(const Viewport& v, Size fb) {
  if (v.width == 0 || v.height == 0) return Viewport{0, 0, fb.width, fb.height};
  return v;
}

bool inside(const Viewport& v, Size fb) {
  return v.x >= 0 && v.y >= 0 && v.width > 0 && v.height > 0 && v.width <= fb.width - v.x && v.height <= fb.height - v.y;
}

bool finite(const Eigen::Vector4f& v) { return v.allFinite(); }

}  // namespace

Status Device::clear(const ClearParams& params) {
  constexpr const char* kSource = "render::Device::clear";
  State& st = state();
  if (!finite(params.color)) return Error(ErrorKind::kInvalid, kSource, "params.color", "expected finite RGBA values");
  if (!(params.depth >= 0.0f && params.depth <= 1.0f)) {
    return Error(ErrorKind::kInvalid, kSource, "params.depth", "expected a depth in [0, 1], found " + std::to_string(params.depth));
  }
  const Size fb = st.backend->framebuffer_size();
  if (fb.width > 0 && fb.height > 0) {  // a minimised window has nothing to clear
    if (Status s = st.backend->clear(params); !s) return s;
  }
  ++st.stats.clears;
  if (st.recording) {
    RecordedCall c;
    c.kind = CallKind::kClear;
    c.viewport = resolve(st.viewport, fb);
    c.size = {c.viewport.width, c.viewport.height};
    c.clear = params;
    st.record(c);
  }
  return Ok{};
}

void Device::set_viewport(const Viewport& viewport) { state().viewport = viewport; }
Viewport Device::viewport() const { return state().viewport; }

Status Device::draw(MeshHandle mesh, ProgramHandle program, const DrawParams& params) {
  constexpr const char* kSource = "render::Device::draw";
  State& st = state();
  auto mesh_rec = st.meshes.get(mesh, kSource, "mesh");
  if (!mesh_rec) return mesh_rec.error();
  auto program_rec = st.programs.get(program, kSource, "program");
  if (!program_rec) return program_rec.error();
  const MeshInfo& m = (*mesh_rec)->info;
  const ProgramRecord& p = **program_rec;

  detail::DrawCommand cmd;
  cmd.mesh_slot = mesh.id - 1;
  cmd.program_slot = program.id - 1;
  cmd.mesh_has_colors = m.has_colors;
  cmd.params = &params;
  if (params.texture.valid()) {
    auto tex = st.textures.get(params.texture, kSource, "params.texture");
    if (!tex) return tex.error();
    cmd.has_texture = true;
    cmd.texture_slot = params.texture.id - 1;
  }
  if (p.info.uses_normals && !m.has_normals) {
    return Error(ErrorKind::kInvalid, kSource, "mesh.normals",
                 "program '" + p.name + "' reads a_normal but mesh " + render::to_string(mesh) + " has no normals");
  }
  if (p.info.uses_uvs && !m.has_uvs) {
    return Error(ErrorKind::kInvalid, kSource, "mesh.uvs", "program '" + p.name + "' reads a_uv but mesh " + render::to_string(mesh) + " has no uvs");
  }
  if (p.info.uses_texture && !cmd.has_texture) {
    return Error(ErrorKind::kInvalid, kSource, "params.texture", "program '" + p.name + "' samples u_texture but no texture was given");
  }
  const bool reads_skin = p.info.uses_joints || p.info.uses_weights;
  if (reads_skin && !m.has_skin) {
    return Error(ErrorKind::kInvalid, kSource, "mesh.joints",
                 "program '" + p.name + "' reads a_joints and a_weights but mesh " + render::to_string(mesh) + " has no joints and weights");
  }
  if (p.info.uses_bones) {
    const std::size_t required = p.info.uses_joints ? std::size_t{m.max_joint} + 1 : 1;
    if (Status s = check_bones(params.bones, required, mesh, kSource, "params.bones"); !s) {
      return Error(ErrorKind::kInvalid, kSource, s.error().field(), "program '" + p.name + "': " + s.error().what());
    }
  }
  if (!(params.point_size >= kMinPointSize && params.point_size <= kMaxPointSize)) {
    return Error(ErrorKind::kInvalid, kSource, "params.point_size", "expected [1, 64] pixels, found " + std::to_string(params.point_size));
  }
  if (!params.mvp.allFinite() || !params.model_view.allFinite() || !finite(params.color)) {
    return Error(ErrorKind::kInvalid, kSource, "params", "expected finite mvp, model_view and color");
  }
  const Size fb = st.backend->framebuffer_size();
  if (fb.width <= 0 || fb.height <= 0) return Ok{};  // a minimised window: nothing to draw into
  cmd.viewport = resolve(st.viewport, fb);
  if (!inside(cmd.viewport, fb)) {
    return Error(ErrorKind::kInvalid, kSource, "viewport",
                 "expected a rectangle inside the " + std::to_string(fb.width) + " x " + std::to_string(fb.height) + " framebuffer, found " +
                     to_string(cmd.viewport));
  }
  if (Status s = st.backend->draw(cmd, m); !s) return s;

  const std::int64_t elements = (params.fill == FillMode::kPoints || m.indices == 0) ? m.vertices : m.indices;
  ++st.stats.draws;
  st.stats.elements_drawn += static_cast<std::uint64_t>(elements);
  if (st.recording) {
    RecordedCall c;
    c.kind = CallKind::kDraw;
    c.id = mesh.id;
    c.generation = mesh.generation;
    c.count = elements;
    c.viewport = cmd.viewport;
    c.size = {cmd.viewport.width, cmd.viewport.height};
    c.program = program;
    c.draw = params;
    c.bones = params.bones.size();
    st.record(c);
  }
  return Ok{};
}

Result<cv::Mat> Device::read_pixels(PixelFormat format) {
  constexpr const char* kSource = "render::Device::read_pixels";
  State& st = state();
  if (format != PixelFormat::kBgr && format != PixelFormat::kBgra) {
    return Error(ErrorKind::kInvalid, kSource, "format", "expected kBgr or kBgra, found " + std::to_string(static_cast<int>(format)));
  }
  const Size fb = st.backend->framebuffer_size();
  if (fb.width <= 0 || fb.height <= 0) {
    return Error(ErrorKind::kInvalid, kSource, "framebuffer",
                 "the framebuffer is " + std::to_string(fb.width) + " x " + std::to_string(fb.height) + " (a minimised window?): nothing to read");
  }
  auto image = st.backend->read_pixels(format);
  if (!image) return image.error();
  RecordedCall c;
  c.kind = CallKind::kReadPixels;
  c.size = {image->cols, image->rows};
  st.record(c);
  return image;
}

Status Device::save_png(const std::filesystem::path& path, PixelFormat format) {
  auto image = read_pixels(format);
  if (!image) return image.error().with_source(path.string());
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(".png", *image, bytes)) {
      return Error(ErrorKind::kIo, path.string(), "", "OpenCV could not encode the picture as PNG");
    }
  } catch (const cv::Exception& e) {
    return Error(ErrorKind::kIo, path.string(), "", std::string("OpenCV could not encode the picture as PNG: ") + e.what());
  }
  return schema::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Status Device::swap_buffers() {
  State& st = state();
  if (Status s = st.backend->swap_buffers(); !s) return s;
  ++st.stats.frames;
  RecordedCall c;
  c.kind = CallKind::kSwapBuffers;
  st.record(c);
  return Ok{};
}

void Device::poll_events() { state().backend->poll_events(0.0); }
void Device::wait_events(double timeout_seconds) {
  state().backend->poll_events(std::isfinite(timeout_seconds) && timeout_seconds > 0.0 ? timeout_seconds : 0.0);
}
bool Device::should_close() const { return state().backend->should_close(); }
void Device::set_should_close(bool value) { state().backend->set_should_close(value); }
bool Device::key_pressed(Key key) { return state().backend->key_pressed(key); }
void* Device::native_window() const { return state().backend->native_window(); }

DeviceStats Device::stats() const {
  const State& st = state();
  DeviceStats s = st.stats;
  s.meshes = st.meshes.alive_count();
  s.textures = st.textures.alive_count();
  s.programs = st.programs.alive_count();
  return s;
}

const std::vector<RecordedCall>& Device::recorded_calls() const { return state().calls; }
void Device::clear_recorded_calls() { state().calls.clear(); }

}  // namespace avateer::render
