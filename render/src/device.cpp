// The Device front end, part 1: creation, lifetime, and resources (meshes, textures, programs).
// Every argument is checked here, before a backend sees it; see backend.h.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "avateer/data_schema/check.h"
#include "avateer/render/device.h"
#include "device_state.h"

namespace avateer::render {

const char* to_string(Backend b) {
  switch (b) {
    case Backend::kNull: return "null";
    case Backend::kEglSurfaceless: return "egl-surfaceless";
    case Backend::kGlfwWindow: return "glfw-window";
  }
  return "unknown";
}

const char* to_string(CallKind k) {
  switch (k) {
    case CallKind::kCreateMesh: return "create_mesh";
    case CallKind::kUpdateMesh: return "update_mesh";
    case CallKind::kDestroyMesh: return "destroy_mesh";
    case CallKind::kCreateTexture: return "create_texture";
    case CallKind::kUpdateTexture: return "update_texture";
    case CallKind::kDestroyTexture: return "destroy_texture";
    case CallKind::kCreateProgram: return "create_program";
    case CallKind::kDestroyProgram: return "destroy_program";
    case CallKind::kClear: return "clear";
    case CallKind::kDraw: return "draw";
    case CallKind::kReadPixels: return "read_pixels";
    case CallKind::kSwapBuffers: return "swap_buffers";
    case CallKind::kResize: return "resize";
    case CallKind::kSkinPositions: return "skin_positions";
  }
  return "unknown";
}

namespace {

constexpr const char* kCreate = "render::Device::create";

Status check_size(int width, int height, const char* source) {
  if (width < 1 || width > kMaxFramebufferSide || height < 1 || height > kMaxFramebufferSide) {
    return Error(
        ErrorKind::kInvalid, source, "width, height",
        "expected each in [1, " + std::to_string(kMaxFramebufferSide) + "] pixels, found " + std::to_string(width) + " x " + std::to_string(height));
  }
  return Ok{};
}

const char* cv_type_name(int type) {
  switch (type) {
    case CV_8UC1: return "CV_8UC1";
    case CV_8UC2: return "CV_8UC2";
    case CV_8UC3: return "CV_8UC3";
    case CV_8UC4: return "CV_8UC4";
    case CV_16UC1: return "CV_16UC1";
    case CV_16UC3: return "CV_16UC3";
    case CV_32FC1: return "CV_32FC1";
    case CV_32FC3: return "CV_32FC3";
    case CV_32FC4: return "CV_32FC4";
    default: return "another type";
  }
}

Status check_image(const cv::Mat& image, int max_side, const char* source) {
  if (image.empty()) return Error(ErrorKind::kInvalid, source, "image", "expected pixels, found an empty cv::Mat");
  if (image.dims != 2) {
    return Error(ErrorKind::kInvalid, source, "image", "expected a 2-D image, found " + std::to_string(image.dims) + " dimensions");
  }
  const int t = image.type();
  if (t != CV_8UC1 && t != CV_8UC3 && t != CV_8UC4) {
    return Error(
        ErrorKind::kUnsupported, source, "image.type",
        std::string("expected CV_8UC1 (gray), CV_8UC3 (BGR) or CV_8UC4 (BGRA), found ") + cv_type_name(t) + " (type " + std::to_string(t) + ")");
  }
  if (image.cols > max_side || image.rows > max_side) {
    return Error(ErrorKind::kInvalid, source, "image",
                 "expected each side at most " + std::to_string(max_side) + " pixels (GL_MAX_TEXTURE_SIZE), found " + std::to_string(image.cols) +
                     " x " + std::to_string(image.rows));
  }
  return Ok{};
}

template <class M>
Status check_update(const M& m, std::int64_t vertices, bool present, const char* field, const char* shape, const char* source) {
  if (!present) {
    return Error(ErrorKind::kInvalid, source, field, std::string("the mesh was created without ") + field + "; create it with them to update them");
  }
  if (m.rows() != vertices) {
    return Error(ErrorKind::kInvalid, source, field,
                 "expected " + std::to_string(vertices) + " rows (" + shape + ", as created), found " + std::to_string(m.rows()));
  }
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!std::isfinite(m.data()[i])) {
      return Error(ErrorKind::kInvalid, source, std::string(field) + "[" + std::to_string(i / m.cols()) + "]",
                   "expected finite numbers, found " + std::to_string(m.data()[i]));
    }
  }
  return Ok{};
}

RecordedCall call_of(CallKind kind, std::uint32_t id, std::uint32_t generation) {
  RecordedCall c;
  c.kind = kind;
  c.id = id;
  c.generation = generation;
  return c;
}

}  // namespace

Device::Device(std::unique_ptr<State> state) : state_(std::move(state)) {}
Device::~Device() = default;
Device::Device(Device&&) noexcept = default;
Device& Device::operator=(Device&&) noexcept = default;

Device::State& Device::state() const {
  AVATEER_CHECK(state_) << "render::Device: used after it was moved from";
  return *state_;
}

Result<Device> Device::create(const DeviceOptions& options) {
  if (Status s = check_size(options.width, options.height, kCreate); !s) return s.error();
  auto state = std::make_unique<State>();
  state->options = options;
  state->recording = options.record_calls || options.backend == Backend::kNull;
  switch (options.backend) {
    case Backend::kNull: state->backend = detail::make_null_backend(options); break;
    case Backend::kEglSurfaceless:
    case Backend::kGlfwWindow: {
      auto made = detail::make_gl_backend(options);
      if (!made) return made.error();
      state->backend = std::move(made.value());
      break;
    }
    default:
      return Error(ErrorKind::kInvalid, kCreate, "options.backend",
                   "expected kNull, kEglSurfaceless or kGlfwWindow, found " + std::to_string(static_cast<int>(options.backend)));
  }
  Device device(std::move(state));
  for (std::size_t i = 0; i < kBuiltinProgramCount; ++i) {
    const auto which = static_cast<BuiltinProgram>(i);
    auto program = device.create_program(builtin_program_source(which));
    if (!program) return program.error().with_source(std::string(kCreate) + ": built-in program");
    device.state_->programs.get(*program, kCreate, "builtin").value()->builtin = true;
    device.state_->builtins[i] = *program;
  }
  device.state_->calls.clear();  // the log starts with the caller's first call
  return device;
}

Backend Device::backend() const { return state().options.backend; }
std::string Device::description() const { return state().backend->description(); }
Size Device::framebuffer_size() const { return state().backend->framebuffer_size(); }
Status Device::make_current() { return state().backend->make_current(); }

Status Device::resize(int width, int height) {
  constexpr const char* kSource = "render::Device::resize";
  if (Status s = check_size(width, height, kSource); !s) return s;
  State& st = state();
  if (Status s = st.backend->resize(width, height); !s) return s;
  RecordedCall c = call_of(CallKind::kResize, 0, 0);
  c.size = {width, height};
  st.record(c);
  return Ok{};
}

// --- Meshes ---

Result<MeshHandle> Device::create_mesh(const MeshData& data) {
  constexpr const char* kSource = "render::Device::create_mesh";
  State& st = state();
  if (Status s = validate_mesh(data, kSource); !s) return s.error();
  MeshRecord record;
  record.info.vertices = data.positions.rows();
  record.info.indices = static_cast<std::int64_t>(data.indices.size());
  record.info.primitive = data.primitive;
  record.info.has_normals = data.normals.rows() > 0;
  record.info.has_uvs = data.uvs.rows() > 0;
  record.info.has_colors = data.colors.rows() > 0;
  record.info.has_skin = data.joints.rows() > 0;
  if (record.info.has_skin) record.info.max_joint = data.joints.maxCoeff();
  const MeshHandle h = st.meshes.allocate(record);
  if (Status s = st.backend->create_mesh(h.id - 1, data); !s) {
    st.meshes.release(h);
    return s.error();
  }
  RecordedCall c = call_of(CallKind::kCreateMesh, h.id, h.generation);
  c.count = record.info.vertices;
  st.record(c);
  return h;
}

namespace {

// The one path for update_positions / update_normals / update_uvs / update_colors: the handle, the attribute's
// presence and shape, then the backend, then the call log.
template <class DeviceState, class M>
Status update_mesh_attribute(DeviceState& st, MeshHandle mesh, const M& values, detail::VertexAttribute attribute, bool (*present)(const MeshInfo&),
                             const char* field, const char* shape, const char* source) {
  auto rec = st.meshes.get(mesh, source, "mesh");
  if (!rec) return rec.error();
  const MeshInfo& info = (*rec)->info;
  if (Status s = check_update(values, info.vertices, present(info), field, shape, source); !s) return s;
  if (Status s = st.backend->update_attribute(mesh.id - 1, attribute, values.data(), static_cast<std::size_t>(values.size())); !s) {
    return s;
  }
  RecordedCall c = call_of(CallKind::kUpdateMesh, mesh.id, mesh.generation);
  c.count = info.vertices;
  st.record(c);
  return Ok{};
}

}  // namespace

Status Device::update_positions(MeshHandle mesh, const VertexPositions& positions) {
  return update_mesh_attribute(
      state(), mesh, positions, detail::VertexAttribute::kPosition, [](const MeshInfo&) { return true; }, "positions", "N x 3",
      "render::Device::update_positions");
}

Status Device::update_normals(MeshHandle mesh, const VertexNormals& normals) {
  return update_mesh_attribute(
      state(), mesh, normals, detail::VertexAttribute::kNormal, [](const MeshInfo& i) { return i.has_normals; }, "normals", "N x 3",
      "render::Device::update_normals");
}

Status Device::update_uvs(MeshHandle mesh, const VertexUvs& uvs) {
  return update_mesh_attribute(
      state(), mesh, uvs, detail::VertexAttribute::kUv, [](const MeshInfo& i) { return i.has_uvs; }, "uvs", "N x 2", "render::Device::update_uvs");
}

Status Device::update_colors(MeshHandle mesh, const VertexColors& colors) {
  return update_mesh_attribute(
      state(), mesh, colors, detail::VertexAttribute::kColor, [](const MeshInfo& i) { return i.has_colors; }, "colors", "N x 4",
      "render::Device::update_colors");
}

Status Device::destroy(MeshHandle mesh) {
  State& st = state();
  auto rec = st.meshes.get(mesh, "render::Device::destroy", "mesh");
  if (!rec) return rec.error();
  st.backend->destroy_mesh(mesh.id - 1);
  st.meshes.release(mesh);
  st.record(call_of(CallKind::kDestroyMesh, mesh.id, mesh.generation));
  return Ok{};
}

bool Device::alive(MeshHandle mesh) const { return state().meshes.alive(mesh); }

Result<MeshInfo> Device::mesh_info(MeshHandle mesh) const {
  auto rec = state().meshes.get(mesh, "render::Device::mesh_info", "mesh");
  if (!rec) return rec.error();
  return (*rec)->info;
}

// --- Textures ---

Result<TextureHandle> Device::create_texture(const cv::Mat& image, const TextureOptions& options) {
  constexpr const char* kSource = "render::Device::create_texture";
  State& st = state();
  if (Status s = check_image(image, st.backend->max_texture_size(), kSource); !s) return s.error();
  const TextureHandle h = st.textures.allocate(TextureRecord{{image.cols, image.rows, image.channels()}, options});
  if (Status s = st.backend->create_texture(h.id - 1, image, options); !s) {
    st.textures.release(h);
    return s.error();
  }
  RecordedCall c = call_of(CallKind::kCreateTexture, h.id, h.generation);
  c.size = {image.cols, image.rows};
  c.count = image.channels();
  st.record(c);
  return h;
}

Status Device::update_texture(TextureHandle texture, const cv::Mat& image) {
  constexpr const char* kSource = "render::Device::update_texture";
  State& st = state();
  auto rec = st.textures.get(texture, kSource, "texture");
  if (!rec) return rec.error();
  if (Status s = check_image(image, st.backend->max_texture_size(), kSource); !s) return s;
  if (Status s = st.backend->update_texture(texture.id - 1, image); !s) return s;
  (*rec)->info = TextureInfo{image.cols, image.rows, image.channels()};
  RecordedCall c = call_of(CallKind::kUpdateTexture, texture.id, texture.generation);
  c.size = {image.cols, image.rows};
  c.count = image.channels();
  st.record(c);
  return Ok{};
}

Status Device::destroy(TextureHandle texture) {
  State& st = state();
  auto rec = st.textures.get(texture, "render::Device::destroy", "texture");
  if (!rec) return rec.error();
  st.backend->destroy_texture(texture.id - 1);
  st.textures.release(texture);
  st.record(call_of(CallKind::kDestroyTexture, texture.id, texture.generation));
  return Ok{};
}

bool Device::alive(TextureHandle texture) const { return state().textures.alive(texture); }

Result<TextureInfo> Device::texture_info(TextureHandle texture) const {
  auto rec = state().textures.get(texture, "render::Device::texture_info", "texture");
  if (!rec) return rec.error();
  return (*rec)->info;
}

// --- Programs ---

Result<ProgramHandle> Device::create_program(const ProgramSource& source) {
  State& st = state();
  const ProgramHandle h = st.programs.allocate(ProgramRecord{{}, source.name, false});
  auto info = st.backend->create_program(h.id - 1, source);
  if (!info) {
    st.programs.release(h);
    return info.error();
  }
  st.programs.get(h, "", "").value()->info = *info;
  st.record(call_of(CallKind::kCreateProgram, h.id, h.generation));
  return h;
}

ProgramHandle Device::builtin_program(BuiltinProgram which) const {
  const auto i = static_cast<std::size_t>(which);
  AVATEER_CHECK(i < kBuiltinProgramCount) << "render::Device::builtin_program: no built-in program " << i;
  return state().builtins[i];
}

Status Device::destroy(ProgramHandle program) {
  constexpr const char* kSource = "render::Device::destroy";
  State& st = state();
  auto rec = st.programs.get(program, kSource, "program");
  if (!rec) return rec.error();
  if ((*rec)->builtin) {
    return Error(ErrorKind::kInvalid, kSource, "program", "'" + (*rec)->name + "' is a built-in program: it lives as long as the device");
  }
  st.backend->destroy_program(program.id - 1);
  st.programs.release(program);
  st.record(call_of(CallKind::kDestroyProgram, program.id, program.generation));
  return Ok{};
}

bool Device::alive(ProgramHandle program) const { return state().programs.alive(program); }

}  // namespace avateer::render
