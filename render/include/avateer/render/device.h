// avateer/render/device.h — the GL layer: one rendering context with its meshes, textures and
// programs, drawing into an offscreen image or a window.
//
// A Device is an OpenGL 3.3 core renderer with one of three backends, chosen at creation:
//   kEglSurfaceless  offscreen, no display server needed: an EGL context on Mesa's surfaceless
//                    platform (EGL_MESA_platform_surfaceless) drawing into a framebuffer object of
//                    DeviceOptions::width x height pixels. For tests, batch renders and servers.
//   kGlfwWindow      a GLFW window (needs an X display, e.g. Xvfb) drawing into its back buffer; an
//                    app runs its loop with poll_events() / should_close() / swap_buffers(), and
//                    may read its own shortcuts with key_pressed().
//   kNull            no GPU at all: validates and records every call, creates handles, draws
//                    nothing; read_pixels() returns the last clear colour; skin_positions()
//                    computes on the CPU. Render logic above this
//                    layer (overlays, avatars) is testable with it on any machine.
// All three share one front end, so handle checks and errors are the same everywhere.
//
//   Result<Device> made = Device::create({.backend = Backend::kEglSurfaceless, .width = 640, .height = 480});
//   if (!made) return made.error();                      // e.g. no EGL device on this machine
//   Device& device = made.value();
//   MeshHandle quad = device.create_mesh(quad_data).value();
//   device.clear({.color = {0, 0, 0, 1}});
//   device.draw(quad, device.builtin_program(BuiltinProgram::kUnlitColor), {.mvp = proj * view});
//   cv::Mat bgra = device.read_pixels().value();         // row 0 is the TOP of the picture
//
// Image convention: read_pixels() and save_png() return the picture as an image is stored, row 0
// at the TOP and y growing down, although GL's framebuffer has its row 0 at the bottom; Viewport
// rectangles are given the same way (y measured from the top row). NDC y = +1 is the top row.
// Colours given to the Device are RGBA floats in [0, 1]; images taken from or given back to
// OpenCV are BGR / BGRA / gray bytes.
//
// Matrices: Eigen::Matrix4f, column vectors (p_clip = mvp * p_model), stored column-major as GL
// wants them; see camera.h for the eye-space and clip-space conventions.
//
// State: each clear() and draw() sets all the GL state it depends on (framebuffer, viewport,
// program, depth, blending, culling, polygon mode, point size), and leaves it set, so other GL
// code sharing a window's context (Dear ImGui, which saves and restores its own) may change GL
// state between our calls.
//
// Ownership: the Device owns every resource it created; destroying the Device releases them all
// and invalidates every handle. Handles are plain values (see handles.h): using one after its
// resource was destroyed returns an Error (kInvalid) and touches nothing.
//
// Thread safety: none. A Device and its context belong to the thread that created it; use it
// only from there. Several Devices may live on one thread, windows and offscreen ones mixed: each
// call makes its own context current first (releasing another API's, since EGL and GLX contexts
// cannot both be current). The GLFW backend must be created and driven from the main thread (a
// GLFW rule). GLFW and the EGL display are process-wide: the last Device using one shuts it down.
//
// A window's frame: poll_events(); clear(); draw()...; read_pixels() if wanted; swap_buffers().
// The back buffer is undefined after a swap, so clear every frame. While the window is minimised
// its framebuffer is 0 x 0: clear() and draw() then do nothing and succeed, read_pixels() fails.
//
// Failures: expected failures (no display, no EGL device, GLSL compile and link errors, bad sizes,
// stale handles, a mesh lacking what a program needs) return an Error naming the function and the
// parameter or field; GLSL errors carry the driver's info log. Nothing is printed. Calling any
// function other than the destructor or move-assignment on a moved-from Device is a programmer
// error (it aborts).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/render/handles.h"
#include "avateer/render/mesh.h"
#include "avateer/render/program.h"

namespace avateer::render {

enum class Backend {
  kNull,
  kEglSurfaceless,
  kGlfwWindow,
};

const char* to_string(Backend b);  // "null", "egl-surfaceless", "glfw-window"

// A key of the keyboard, for Device::key_pressed(): Escape, Enter, Space, or a letter key (named by
// its place on a US layout, whatever the user's layout types there).
enum class Key { kEscape, kEnter, kSpace, kA, kB, kC, kD, kE, kF, kG, kH, kI, kJ, kK, kL, kM, kN, kO, kP, kQ, kR, kS, kT, kU, kV, kW, kX, kY, kZ };

// Largest framebuffer side we ask for, in pixels (8K; GL 3.3 guarantees only 1024 per side, the
// real limit is checked at creation).
inline constexpr int kMaxFramebufferSide = 8192;

// Every field has a usable default; set the others with designated initializers.
struct DeviceOptions {
  Backend backend = Backend::kNull;
  // The target's size in pixels, each in [1, kMaxFramebufferSide]: the offscreen framebuffer
  // (kNull, kEglSurfaceless) or the window's client area in screen coordinates (kGlfwWindow; on a
  // HiDPI screen its framebuffer may have more pixels, see framebuffer_size()).
  int width = 640;
  int height = 480;
  // kGlfwWindow only.
  std::string window_title = "avateer";
  bool window_visible = true;
  bool window_resizable = true;
  bool vsync = true;  // swap_buffers() waits for the display's refresh
  // Keep a log of every successful call in recorded_calls() (it grows, and allocates, until
  // clear_recorded_calls()). Always on for kNull.
  bool record_calls = false;
};

struct Size {
  int width = 0;   // pixels
  int height = 0;  // pixels
  bool operator==(const Size&) const = default;
};

// A rectangle of the framebuffer in pixels, y measured from the TOP row (image convention). A
// zero width or height means "the whole framebuffer, whatever its size is at the time of the draw".
struct Viewport {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  bool operator==(const Viewport&) const = default;
};

enum class PixelFormat {
  kBgr,   // CV_8UC3
  kBgra,  // CV_8UC4
};

struct ClearParams {
  bool clear_color = true;
  Eigen::Vector4f color = Eigen::Vector4f(0.0f, 0.0f, 0.0f, 1.0f);  // RGBA in [0, 1]
  bool clear_depth = true;
  float depth = 1.0f;  // in [0, 1]; 1 is the far plane
};

// How a draw turns a mesh's primitives into pixels.
enum class FillMode {
  kSolid,      // triangles filled, lines and points as they are
  kWireframe,  // the edges of each triangle, 1 pixel wide (lines and points as they are)
  kPoints,     // every vertex once, as a square point of DrawParams::point_size pixels
};

struct DrawParams {
  Eigen::Matrix4f mvp = Eigen::Matrix4f::Identity();         // model -> clip space (u_mvp)
  Eigen::Matrix4f model_view = Eigen::Matrix4f::Identity();  // model -> eye space (lighting)
  Eigen::Vector4f color = Eigen::Vector4f::Ones();           // RGBA in [0, 1], multiplies (u_color)
  TextureHandle texture;                                     // sampled by programs that use u_texture; none by default
  FillMode fill = FillMode::kSolid;
  float point_size = 1.0f;  // pixels, in [1, 64], for FillMode::kPoints and point meshes
  // Keep only fragments strictly nearer than (depth less than) the depth buffer's: drawing the
  // same surface twice draws it once, unless the depth is cleared or depth_test is false.
  bool depth_test = true;
  bool depth_write = true;       // write the depth of kept fragments
  bool blend = false;            // rgb = src * src.a + dst * (1 - src.a), a = src.a + dst.a * (1 - src.a)
  bool cull_back_faces = false;  // drop clockwise (back-facing) triangles
  // The joint matrices of a skinned draw (u_bones, program.h): model -> model, column vectors, so
  // that a vertex moves to sum_k w_k * bones[j_k] * (p, 1). Programs that use the Bones block
  // need 1 to kMaxBones finite matrices, more than the mesh's largest joint index; other programs
  // ignore them. Typically bones[j] = global_transform(joint j) * inverse_bind_matrix(j) (glTF).
  std::vector<Eigen::Matrix4f> bones;
};

enum class TextureFilter { kLinear, kNearest };
enum class TextureWrap { kClampToEdge, kRepeat };

struct TextureOptions {
  TextureFilter filter = TextureFilter::kLinear;
  TextureWrap wrap = TextureWrap::kClampToEdge;
  bool mipmaps = false;  // build mipmaps (also on every update) and filter between them
};

// What a mesh holds, as created.
struct MeshInfo {
  std::int64_t vertices = 0;
  std::int64_t indices = 0;  // 0 when the mesh draws its vertices in order
  Primitive primitive = Primitive::kTriangles;
  bool has_normals = false;
  bool has_uvs = false;
  bool has_colors = false;
  bool has_skin = false;        // joints and weights
  std::uint16_t max_joint = 0;  // the largest joint index in MeshData::joints (0 without a skin)
};

struct TextureInfo {
  int width = 0;     // pixels
  int height = 0;    // pixels
  int channels = 0;  // 1 (gray), 3 (BGR) or 4 (BGRA), as last uploaded
};

// Counters since the Device was created.
struct DeviceStats {
  std::size_t meshes = 0;    // alive now
  std::size_t textures = 0;  // alive now
  std::size_t programs = 0;  // alive now, the built-in programs included
  std::uint64_t clears = 0;
  std::uint64_t draws = 0;
  std::uint64_t elements_drawn = 0;  // indices (or vertices) sent to the GPU by draws
  std::uint64_t frames = 0;          // swap_buffers() calls
};

enum class CallKind {
  kCreateMesh,
  kUpdateMesh,
  kDestroyMesh,
  kCreateTexture,
  kUpdateTexture,
  kDestroyTexture,
  kCreateProgram,
  kDestroyProgram,
  kClear,
  kDraw,
  kReadPixels,
  kSwapBuffers,
  kResize,
  kSkinPositions,
};

const char* to_string(CallKind k);

// One successful call, as recorded when recording is on. Fields not listed for a kind are zero.
struct RecordedCall {
  CallKind kind = CallKind::kClear;
  std::uint32_t id = 0;  // the resource's handle (the mesh, for kDraw and kSkinPositions)
  std::uint32_t generation = 0;
  std::int64_t count = 0;  // meshes, kSkinPositions: vertices; kDraw: elements drawn
  std::size_t bones = 0;   // kDraw: params.bones.size() (whether the program used them or not);
                           // kSkinPositions: bones.size()
  Size size;               // textures, kReadPixels, kResize: image size; kClear, kDraw: viewport size
  Viewport viewport;       // kClear, kDraw: the viewport resolved to pixels
  ProgramHandle program;   // kDraw
  DrawParams draw;         // kDraw
  ClearParams clear;       // kClear
};

class Device {
 public:
  // Makes the context (and window) and compiles the built-in programs. Fails with kInvalid on a
  // bad size, kUnsupported when the backend cannot run here (no EGL surfaceless platform, no
  // display for GLFW, no OpenGL 3.3 core context), naming what was missing.
  static Result<Device> create(const DeviceOptions& options);

  ~Device();
  Device(Device&&) noexcept;
  Device& operator=(Device&&) noexcept;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  Backend backend() const;
  // The GL version and renderer ("4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (...)"), or "null".
  std::string description() const;
  // The drawable's size in pixels (a window's framebuffer may differ from its size in screen
  // coordinates, and changes when the user resizes it).
  Size framebuffer_size() const;
  // Offscreen: re-makes the framebuffer at the new size (its content is lost). Window: asks the
  // window system for that client size, which takes effect once it grants it (after
  // poll_events()). Sizes in [1, kMaxFramebufferSide]; fails with kInvalid otherwise.
  Status resize(int width, int height);
  // Makes this Device's context current on the calling thread (each call below does it too; this
  // is for other GL code, such as Dear ImGui, that shares a window's context).
  Status make_current();

  // --- Meshes ---
  // Uploads a copy of `data` (see validate_mesh() for the rules; its errors are returned).
  Result<MeshHandle> create_mesh(const MeshData& data);
  // Replace the positions (N x 3) / normals (N x 3) / texture coordinates (N x 2, v down as in
  // mesh.h) / colours (N x 4) of a mesh, N as created, in place. An attribute the mesh was created
  // without cannot be added (kInvalid, naming it: "uvs", ...); a wrong row count or a non-finite
  // value is refused the same way ("uvs[i]"), and the mesh keeps what it had.
  Status update_positions(MeshHandle mesh, const VertexPositions& positions);
  Status update_normals(MeshHandle mesh, const VertexNormals& normals);
  Status update_uvs(MeshHandle mesh, const VertexUvs& uvs);
  Status update_colors(MeshHandle mesh, const VertexColors& colors);
  Status destroy(MeshHandle mesh);
  bool alive(MeshHandle mesh) const;
  Result<MeshInfo> mesh_info(MeshHandle mesh) const;

  // --- Textures ---
  // Uploads an 8-bit image: CV_8UC1 (gray, sampled as (g, g, g, 1)), CV_8UC3 (BGR, alpha 1) or
  // CV_8UC4 (BGRA); row 0 is the top of the image, at v = 0 (see mesh.h). Fails with
  // kUnsupported on another type, kInvalid on an empty image or a side over the GL limit.
  Result<TextureHandle> create_texture(const cv::Mat& image, const TextureOptions& options = {});
  // Replaces the texture's pixels; size and channel count may change.
  Status update_texture(TextureHandle texture, const cv::Mat& image);
  Status destroy(TextureHandle texture);
  bool alive(TextureHandle texture) const;
  Result<TextureInfo> texture_info(TextureHandle texture) const;

  // --- Programs (see program.h for the GLSL interface) ---
  // Compiles and links. Fails with kInvalid naming the program and the stage ("vertex shader",
  // "fragment shader", "link") with the driver's info log. The null backend compiles nothing: it
  // refuses only empty sources, and finds which inputs a program uses by their names in the text.
  Result<ProgramHandle> create_program(const ProgramSource& source);
  // A built-in program, made with the Device; it lives as long as the Device and cannot be destroyed.
  ProgramHandle builtin_program(BuiltinProgram which) const;
  Status destroy(ProgramHandle program);
  bool alive(ProgramHandle program) const;

  // --- Drawing ---
  // Clears the whole framebuffer (not only the viewport).
  Status clear(const ClearParams& params = {});
  // Sets the viewport for the following draws; must lie inside the framebuffer when drawing.
  void set_viewport(const Viewport& viewport);
  Viewport viewport() const;  // as set
  // Draws a mesh with a program. Fails with kInvalid, drawing nothing, on a stale handle, a mesh
  // without the normals, uvs or skin the program uses ("mesh.normals", "mesh.uvs",
  // "mesh.joints"), a program that samples u_texture without a texture, a skinning program given
  // no bones, more than kMaxBones, non-finite ones, or no more bones than the mesh's largest joint
  // index ("params.bones", "params.bones[i]"), a point_size outside [1, 64], or a viewport
  // outside the framebuffer. Uploading the bones allocates nothing (recording a call copies them).
  Status draw(MeshHandle mesh, ProgramHandle program, const DrawParams& params);

  // --- Skinning readback, for tests and verification ---
  // The mesh's positions after linear-blend skinning with `bones` (program.h; the same conventions
  // and checks as DrawParams::bones): N x 3, in the mesh's vertex order, model units.
  //   GL backends: runs the very GLSL skinning function the skinned programs draw with, in a vertex
  //     shader whose output is captured by transform feedback (rasterizer discarded, the
  //     framebuffer untouched), and reads it back: slow (a GPU round trip), not for every frame.
  //   kNull: computes the same formula on the CPU, in float, from the positions as last uploaded.
  // Fails with kInvalid on a stale handle, a mesh without a skin ("mesh.joints"), or bad bones
  // ("bones", "bones[i]"). Works while a window is minimised.
  Result<VertexPositions> skin_positions(MeshHandle mesh, const std::vector<Eigen::Matrix4f>& bones);

  // --- Readback ---
  // The framebuffer as a new image (CV_8UC3 BGR or CV_8UC4 BGRA), framebuffer_size() pixels, row 0
  // at the TOP. For a window, read before swap_buffers(): after a swap the back buffer is undefined.
  Result<cv::Mat> read_pixels(PixelFormat format = PixelFormat::kBgra);
  // read_pixels() encoded as PNG (OpenCV) and written atomically (schema::write_file_atomic).
  // Fails with kIo naming the path.
  Status save_png(const std::filesystem::path& path, PixelFormat format = PixelFormat::kBgr);

  // --- The frame loop (a window's; the offscreen backends count frames and do nothing else) ---
  Status swap_buffers();
  void poll_events();                        // handles pending window events, returns at once
  void wait_events(double timeout_seconds);  // waits up to that long for an event, then handles them
  bool should_close() const;                 // the user asked to close the window
  void set_should_close(bool value);
  // Whether the user pressed `key` in the window: it is down now, or was down at some time since
  // the previous key_pressed() call for it, as of the last poll_events() / wait_events() (GLFW's
  // sticky keys, turned on for the window by the first call: a tap between two frames is seen
  // once). For a window's own shortcuts (Esc to quit); Dear ImGui programs read the keyboard
  // through ImGui. Always false for kNull and kEglSurfaceless, which have no keyboard.
  bool key_pressed(Key key);
  // The GLFWwindow* of a kGlfwWindow Device (for Dear ImGui's GLFW backend, input callbacks);
  // nullptr for the other backends. Owned by the Device: do not destroy it.
  void* native_window() const;

  // --- Introspection ---
  DeviceStats stats() const;
  const std::vector<RecordedCall>& recorded_calls() const;  // empty unless recording
  void clear_recorded_calls();

  struct State;  // the implementation, in render/src

 private:
  explicit Device(std::unique_ptr<State> state);
  State& state() const;  // aborts on a moved-from Device
  std::unique_ptr<State> state_;
};

}  // namespace avateer::render
