// render/src/backend.h — what a backend does, once the front end (device.cpp) has checked a call.
//
// The front end owns the handle pools and validates every argument; a backend only executes, on
// resources it keeps per slot index (the handle's id - 1). A backend is never given a stale slot,
// a mesh lacking what a program needs, or an image of an unsupported type.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "avateer/data_schema/result.h"
#include "avateer/render/device.h"

namespace avateer::render::detail {

// What a linked program reads, so the front end can check each draw.
struct ProgramInfo {
  bool uses_normals = false;
  bool uses_uvs = false;
  bool uses_colors = false;
  bool uses_texture = false;
  bool uses_joints = false;   // a_joints
  bool uses_weights = false;  // a_weights
  bool uses_bones = false;    // the Bones uniform block
};

enum class VertexAttribute { kPosition = 0, kNormal = 1, kUv = 2, kColor = 3, kJoints = 4, kWeights = 5 };

// A checked draw: slots resolved, the viewport resolved to pixels inside the framebuffer (y from
// the top, as in the public API), the element range to draw.
struct DrawCommand {
  std::uint32_t mesh_slot = 0;
  std::uint32_t program_slot = 0;
  bool has_texture = false;
  std::uint32_t texture_slot = 0;
  bool mesh_has_colors = false;
  Viewport viewport;
  const DrawParams* params = nullptr;
};

class BackendImpl {
 public:
  virtual ~BackendImpl() = default;

  virtual std::string description() const = 0;
  virtual Status make_current() = 0;
  virtual Size framebuffer_size() const = 0;
  virtual Status resize(int width, int height) = 0;

  virtual Status create_mesh(std::uint32_t slot, const MeshData& data) = 0;
  // `floats` holds rows x components floats, row-major (the Eigen types of mesh.h); `which` is
  // kPosition, kNormal, kUv or kColor, an attribute the mesh was created with.
  virtual Status update_attribute(std::uint32_t slot, VertexAttribute which, const float* floats, std::size_t count) = 0;
  virtual void destroy_mesh(std::uint32_t slot) = 0;

  // `image` is CV_8UC1, CV_8UC3 or CV_8UC4, non-empty, within the size limit.
  virtual Status create_texture(std::uint32_t slot, const cv::Mat& image, const TextureOptions& options) = 0;
  virtual Status update_texture(std::uint32_t slot, const cv::Mat& image) = 0;
  virtual void destroy_texture(std::uint32_t slot) = 0;
  virtual int max_texture_size() const = 0;

  virtual Result<ProgramInfo> create_program(std::uint32_t slot, const ProgramSource& source) = 0;
  virtual void destroy_program(std::uint32_t slot) = 0;

  virtual Status clear(const ClearParams& params) = 0;
  virtual Status draw(const DrawCommand& command, const MeshInfo& mesh) = 0;
  virtual Result<cv::Mat> read_pixels(PixelFormat format) = 0;
  // The mesh has a skin; `bones` holds 1 to kMaxBones finite matrices, more than mesh.max_joint.
  virtual Result<VertexPositions> skin_positions(std::uint32_t mesh_slot, const MeshInfo& mesh, const std::vector<Eigen::Matrix4f>& bones) = 0;

  virtual Status swap_buffers() = 0;
  virtual void poll_events(double wait_seconds) = 0;  // <= 0: handle pending events, do not wait
  virtual bool should_close() const = 0;
  virtual void set_should_close(bool value) = 0;
  virtual bool key_pressed(Key key) = 0;  // see Device::key_pressed()
  virtual void* native_window() const = 0;
};

std::unique_ptr<BackendImpl> make_null_backend(const DeviceOptions& options);
// kEglSurfaceless or kGlfwWindow.
Result<std::unique_ptr<BackendImpl>> make_gl_backend(const DeviceOptions& options);

}  // namespace avateer::render::detail
