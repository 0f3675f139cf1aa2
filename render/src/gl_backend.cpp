// The OpenGL 3.3 core backend, shared by the EGL surfaceless and GLFW window contexts: meshes as
// vertex arrays, textures, programs, clearing, drawing and readback.
#include <Eigen/LU>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "backend.h"
#include "gl.h"
#include "gl_context.h"
#include "gl_program.h"
#include "gl_skinning.h"

namespace avateer::render::detail {
namespace {

constexpr const char* kSource = "render::Device";
constexpr int kAttributeCount = 6;
// position, normal, uv, color, joints, weights (joints are unsigned shorts, the others floats)
constexpr std::array<int, kAttributeCount> kComponents = {3, 3, 2, 4, 4, 4};
constexpr int kJoints = static_cast<int>(VertexAttribute::kJoints);

struct GlMesh {
  GLuint vao = 0;
  std::array<GLuint, kAttributeCount> vbo{};  // 0 where the mesh has no such attribute
  GLuint ebo = 0;
  GLsizei vertices = 0;
  GLsizei indices = 0;
  GLenum mode = GL_TRIANGLES;
};

struct GlTexture {
  GLuint texture = 0;
  TextureOptions options;
};

GLenum gl_mode(Primitive p) {
  switch (p) {
    case Primitive::kTriangles: return GL_TRIANGLES;
    case Primitive::kLines: return GL_LINES;
    case Primitive::kPoints: return GL_POINTS;
  }
  return GL_TRIANGLES;
}

Status gl_status(const char* what) {
  const GLenum e = take_gl_error();
  if (e == GL_NO_ERROR) return Ok{};
  return Error(e == GL_OUT_OF_MEMORY ? ErrorKind::kTooLarge : ErrorKind::kUnsupported, kSource, what, gl_error_name(e));
}

// Uploads `image` (CV_8UC1/3/4, any row stride) into the bound GL_TEXTURE_2D.
void upload_image(const cv::Mat& image, const TextureOptions& options) {
  const int channels = image.channels();
  const GLint internal = channels == 1 ? GL_R8 : channels == 3 ? GL_RGB8 : GL_RGBA8;
  const GLenum format = channels == 1 ? GL_RED : channels == 3 ? GL_BGR : GL_BGRA;
  const std::size_t pixel = image.elemSize();
  cv::Mat packed = image.step[0] % pixel == 0 ? image : image.clone();
  glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(packed.step[0] / pixel));
  glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
  glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
  // Image row 0 (the top) goes first, so it lands at t = 0: uv v = 0 is the top (mesh.h).
  glTexImage2D(GL_TEXTURE_2D, 0, internal, packed.cols, packed.rows, 0, format, GL_UNSIGNED_BYTE, packed.data);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  const GLint gray[4] = {GL_RED, GL_RED, GL_RED, GL_ONE};
  const GLint identity[4] = {GL_RED, GL_GREEN, GL_BLUE, GL_ALPHA};
  glTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_RGBA, channels == 1 ? gray : identity);
  if (options.mipmaps) glGenerateMipmap(GL_TEXTURE_2D);
}

class GlBackend final : public BackendImpl {
 public:
  explicit GlBackend(std::unique_ptr<GlContext> context) : context_(std::move(context)) {
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture_size_);
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    description_ = std::string(version ? version : "?") + " / " + (renderer ? renderer : "?");
  }

  ~GlBackend() override {
    if (!context_->make_current()) return;  // the context is gone, and its objects with it
    for (std::size_t i = 0; i < meshes_.size(); ++i) destroy_mesh(static_cast<std::uint32_t>(i));
    for (std::size_t i = 0; i < textures_.size(); ++i) destroy_texture(static_cast<std::uint32_t>(i));
    for (std::size_t i = 0; i < programs_.size(); ++i) destroy_program(static_cast<std::uint32_t>(i));
    skinning_.release();
  }

  std::string description() const override { return description_; }
  Status make_current() override { return context_->make_current(); }
  Size framebuffer_size() const override { return context_->framebuffer_size(); }
  Status resize(int width, int height) override { return context_->resize(width, height); }

  Status create_mesh(std::uint32_t slot, const MeshData& data) override {
    if (Status s = context_->make_current(); !s) return s;
    if (meshes_.size() <= slot) meshes_.resize(slot + 1);
    GlMesh& m = meshes_[slot];
    m = GlMesh{};
    m.vertices = static_cast<GLsizei>(data.positions.rows());
    m.indices = static_cast<GLsizei>(data.indices.size());
    m.mode = gl_mode(data.primitive);
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    const bool skin = data.joints.rows() > 0;
    const std::array<const void*, kAttributeCount> sources = {data.positions.data(),
                                                              data.normals.rows() ? data.normals.data() : nullptr,
                                                              data.uvs.rows() ? data.uvs.data() : nullptr,
                                                              data.colors.rows() ? data.colors.data() : nullptr,
                                                              skin ? data.joints.data() : nullptr,
                                                              skin ? data.weights.data() : nullptr};
    for (int a = 0; a < kAttributeCount; ++a) {
      if (!sources[a]) {
        glDisableVertexAttribArray(a);
        continue;
      }
      const std::size_t scalar = a == kJoints ? sizeof(std::uint16_t) : sizeof(float);
      glGenBuffers(1, &m.vbo[a]);
      glBindBuffer(GL_ARRAY_BUFFER, m.vbo[a]);
      const auto bytes = static_cast<GLsizeiptr>(scalar * kComponents[a] * static_cast<std::size_t>(m.vertices));
      glBufferData(GL_ARRAY_BUFFER, bytes, sources[a], a == kJoints ? GL_STATIC_DRAW : GL_DYNAMIC_DRAW);
      if (a == kJoints) {
        glVertexAttribIPointer(a, kComponents[a], GL_UNSIGNED_SHORT, 0, nullptr);  // integers in the shader
      } else {
        glVertexAttribPointer(a, kComponents[a], GL_FLOAT, GL_FALSE, 0, nullptr);
      }
      glEnableVertexAttribArray(a);
    }
    if (m.indices > 0) {
      glGenBuffers(1, &m.ebo);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ebo);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(sizeof(std::uint32_t) * data.indices.size()), data.indices.data(),
                   GL_STATIC_DRAW);
    }
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    if (Status s = gl_status("create_mesh"); !s) {
      destroy_mesh(slot);
      return s;
    }
    return Ok{};
  }

  Status update_attribute(std::uint32_t slot, VertexAttribute which, const float* floats, std::size_t count) override {
    if (Status s = context_->make_current(); !s) return s;
    const GLuint vbo = meshes_[slot].vbo[static_cast<int>(which)];
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(count * sizeof(float)), floats);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    return gl_status("update_mesh");
  }

  void destroy_mesh(std::uint32_t slot) override {
    if (slot >= meshes_.size() || !context_->make_current()) return;
    GlMesh& m = meshes_[slot];
    if (m.vao) glDeleteVertexArrays(1, &m.vao);
    for (GLuint& b : m.vbo) {
      if (b) glDeleteBuffers(1, &b);
    }
    if (m.ebo) glDeleteBuffers(1, &m.ebo);
    m = GlMesh{};
  }

  Status create_texture(std::uint32_t slot, const cv::Mat& image, const TextureOptions& options) override {
    if (Status s = context_->make_current(); !s) return s;
    if (textures_.size() <= slot) textures_.resize(slot + 1);
    GlTexture& t = textures_[slot];
    t = GlTexture{0, options};
    glGenTextures(1, &t.texture);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, t.texture);
    const bool linear = options.filter == TextureFilter::kLinear;
    const GLint min_filter = options.mipmaps ? (linear ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_NEAREST) : (linear ? GL_LINEAR : GL_NEAREST);
    const GLint wrap = options.wrap == TextureWrap::kRepeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min_filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, linear ? GL_LINEAR : GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
    upload_image(image, options);
    glBindTexture(GL_TEXTURE_2D, 0);
    if (Status s = gl_status("create_texture"); !s) {
      destroy_texture(slot);
      return s;
    }
    return Ok{};
  }

  Status update_texture(std::uint32_t slot, const cv::Mat& image) override {
    if (Status s = context_->make_current(); !s) return s;
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, textures_[slot].texture);
    upload_image(image, textures_[slot].options);
    glBindTexture(GL_TEXTURE_2D, 0);
    return gl_status("update_texture");
  }

  void destroy_texture(std::uint32_t slot) override {
    if (slot >= textures_.size() || !context_->make_current()) return;
    if (textures_[slot].texture) glDeleteTextures(1, &textures_[slot].texture);
    textures_[slot] = GlTexture{};
  }

  int max_texture_size() const override { return max_texture_size_; }

  Result<ProgramInfo> create_program(std::uint32_t slot, const ProgramSource& source) override {
    if (Status s = context_->make_current(); !s) return s.error();
    auto program = compile_gl_program(source);
    if (!program) return program.error();
    if (programs_.size() <= slot) programs_.resize(slot + 1);
    programs_[slot] = *program;
    return program->info;
  }

  void destroy_program(std::uint32_t slot) override {
    if (slot >= programs_.size() || !context_->make_current()) return;
    if (programs_[slot].program) glDeleteProgram(programs_[slot].program);
    programs_[slot] = GlProgram{};
  }

  Status clear(const ClearParams& params) override {
    if (Status s = context_->make_current(); !s) return s;
    glBindFramebuffer(GL_FRAMEBUFFER, context_->framebuffer());
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_RASTERIZER_DISCARD);  // it would discard the clear too
    GLbitfield mask = 0;
    if (params.clear_color) {
      glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      glClearColor(params.color[0], params.color[1], params.color[2], params.color[3]);
      mask |= GL_COLOR_BUFFER_BIT;
    }
    if (params.clear_depth) {
      glDepthMask(GL_TRUE);
      glClearDepth(params.depth);
      mask |= GL_DEPTH_BUFFER_BIT;
    }
    if (mask) glClear(mask);
    return Ok{};
  }

  Status draw(const DrawCommand& cmd, const MeshInfo& info) override {
    if (Status s = context_->make_current(); !s) return s;
    const DrawParams& p = *cmd.params;
    const GlMesh& m = meshes_[cmd.mesh_slot];
    const GlProgram& prog = programs_[cmd.program_slot];
    const Size fb = context_->framebuffer_size();

    glBindFramebuffer(GL_FRAMEBUFFER, context_->framebuffer());
    // Our viewport's y runs down from the top row; GL's runs up from the bottom row.
    glViewport(cmd.viewport.x, fb.height - cmd.viewport.y - cmd.viewport.height, cmd.viewport.width, cmd.viewport.height);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_RASTERIZER_DISCARD);  // skin_positions() turns it on and off again
    glDisable(GL_DITHER);
    glDisable(GL_FRAMEBUFFER_SRGB);
    glDisable(GL_STENCIL_TEST);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    // Depth testing stays on with GL_ALWAYS when "off", so that depth_write still means what it says.
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(p.depth_test ? GL_LESS : GL_ALWAYS);
    glDepthMask(p.depth_write ? GL_TRUE : GL_FALSE);
    if (p.blend) {
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    } else {
      glDisable(GL_BLEND);
    }
    if (p.cull_back_faces) {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
      glFrontFace(GL_CCW);
    } else {
      glDisable(GL_CULL_FACE);
    }
    glPolygonMode(GL_FRONT_AND_BACK, p.fill == FillMode::kWireframe ? GL_LINE : GL_FILL);
    glDisable(GL_PROGRAM_POINT_SIZE);
    glPointSize(p.point_size);

    glUseProgram(prog.program);
    if (prog.u_mvp >= 0) glUniformMatrix4fv(prog.u_mvp, 1, GL_FALSE, p.mvp.data());
    if (prog.u_model_view >= 0) glUniformMatrix4fv(prog.u_model_view, 1, GL_FALSE, p.model_view.data());
    if (prog.u_normal_matrix >= 0) {
      const Eigen::Matrix3f linear = p.model_view.topLeftCorner<3, 3>();
      Eigen::Matrix3f normal_matrix = linear;  // a singular model-view keeps itself
      bool invertible = false;
      Eigen::Matrix3f inverse;
      linear.computeInverseWithCheck(inverse, invertible);
      if (invertible) normal_matrix = inverse.transpose();
      glUniformMatrix3fv(prog.u_normal_matrix, 1, GL_FALSE, normal_matrix.data());
    }
    if (prog.u_color >= 0) glUniform4fv(prog.u_color, 1, p.color.data());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, cmd.has_texture ? textures_[cmd.texture_slot].texture : 0);
    if (prog.info.uses_bones) skinning_.bind_bones(p.bones);

    glBindVertexArray(m.vao);
    // The generic value a_color reads when the mesh has no colours (not part of the vertex array).
    if (!cmd.mesh_has_colors) glVertexAttrib4f(static_cast<GLuint>(VertexAttribute::kColor), 1.0f, 1.0f, 1.0f, 1.0f);
    if (p.fill == FillMode::kPoints) {
      glDrawArrays(GL_POINTS, 0, m.vertices);
    } else if (info.indices > 0) {
      glDrawElements(m.mode, m.indices, GL_UNSIGNED_INT, nullptr);
    } else {
      glDrawArrays(m.mode, 0, m.vertices);
    }
    glBindVertexArray(0);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    return gl_status("draw");
  }

  Result<cv::Mat> read_pixels(PixelFormat format) override {
    if (Status s = context_->make_current(); !s) return s.error();
    const Size fb = context_->framebuffer_size();
    const bool bgra = format == PixelFormat::kBgra;
    cv::Mat image(fb.height, fb.width, bgra ? CV_8UC4 : CV_8UC3);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, context_->framebuffer());
    glReadBuffer(context_->read_buffer());
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    glPixelStorei(GL_PACK_SKIP_ROWS, 0);
    glPixelStorei(GL_PACK_SKIP_PIXELS, 0);
    glReadPixels(0, 0, fb.width, fb.height, bgra ? GL_BGRA : GL_BGR, GL_UNSIGNED_BYTE, image.data);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    if (Status s = gl_status("read_pixels"); !s) return s.error();
    // GL's row 0 is the bottom of the picture; ours is the top.
    cv::flip(image, image, 0);
    return image;
  }

  Result<VertexPositions> skin_positions(std::uint32_t mesh_slot, const MeshInfo&, const std::vector<Eigen::Matrix4f>& bones) override {
    if (Status s = context_->make_current(); !s) return s.error();
    const GlMesh& m = meshes_[mesh_slot];
    auto positions = skinning_.skin_positions(m.vao, m.vertices, bones);
    if (Status s = gl_status("skin_positions"); !s) return s.error();
    return positions;
  }

  Status swap_buffers() override { return context_->swap_buffers(); }
  void poll_events(double wait_seconds) override { context_->poll_events(wait_seconds); }
  bool should_close() const override { return context_->should_close(); }
  void set_should_close(bool value) override { context_->set_should_close(value); }
  bool key_pressed(Key key) override { return context_->key_pressed(key); }
  void* native_window() const override { return context_->native_window(); }

 private:
  std::unique_ptr<GlContext> context_;  // first member: destroyed last, after our objects
  std::vector<GlMesh> meshes_;
  std::vector<GlTexture> textures_;
  std::vector<GlProgram> programs_;
  GlSkinning skinning_;
  GLint max_texture_size_ = 0;
  std::string description_;
};

}  // namespace

Result<std::unique_ptr<BackendImpl>> make_gl_backend(const DeviceOptions& options) {
  auto context = options.backend == Backend::kGlfwWindow ? create_glfw_context(options) : create_egl_surfaceless_context(options);
  if (!context) return context.error();
  return std::unique_ptr<BackendImpl>(std::make_unique<GlBackend>(std::move(context.value())));
}

}  // namespace avateer::render::detail
