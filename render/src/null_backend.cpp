// The null backend: no GPU. It keeps the framebuffer size and the last clear colour, so that
// read_pixels() returns a cleared image, and draws nothing. The front end records the calls. It
// keeps the positions and skin of skinned meshes, to compute skin_positions() on the CPU.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "backend.h"

namespace avateer::render::detail {
namespace {

// The texture size limit the null backend reports (a common GL_MAX_TEXTURE_SIZE).
constexpr int kNullMaxTextureSize = 16384;

unsigned char to_byte(float c) { return static_cast<unsigned char>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

// What skin_positions() needs of a skinned mesh (nothing for the others).
struct NullSkin {
  VertexPositions positions;
  VertexJoints joints;
  VertexWeights weights;
};

bool mentions(const ProgramSource& s, const char* name) {
  return s.vertex.find(name) != std::string::npos || s.fragment.find(name) != std::string::npos;
}

class NullBackend final : public BackendImpl {
 public:
  explicit NullBackend(const DeviceOptions& options) : size_{options.width, options.height} {}

  std::string description() const override { return "null"; }
  Status make_current() override { return Ok{}; }
  Size framebuffer_size() const override { return size_; }
  Status resize(int width, int height) override {
    size_ = {width, height};
    return Ok{};
  }

  Status create_mesh(std::uint32_t slot, const MeshData& data) override {
    if (skins_.size() <= slot) skins_.resize(slot + 1);
    skins_[slot] = NullSkin{};
    if (data.joints.rows() > 0) skins_[slot] = NullSkin{data.positions, data.joints, data.weights};
    return Ok{};
  }
  Status update_attribute(std::uint32_t slot, VertexAttribute which, const float* floats, std::size_t count) override {
    if (which != VertexAttribute::kPosition || slot >= skins_.size()) return Ok{};
    VertexPositions& p = skins_[slot].positions;
    if (static_cast<std::size_t>(p.size()) == count) std::memcpy(p.data(), floats, count * sizeof(float));
    return Ok{};
  }
  void destroy_mesh(std::uint32_t slot) override {
    if (slot < skins_.size()) skins_[slot] = NullSkin{};
  }

  Status create_texture(std::uint32_t, const cv::Mat&, const TextureOptions&) override { return Ok{}; }
  Status update_texture(std::uint32_t, const cv::Mat&) override { return Ok{}; }
  void destroy_texture(std::uint32_t) override {}
  int max_texture_size() const override { return kNullMaxTextureSize; }

  Result<ProgramInfo> create_program(std::uint32_t, const ProgramSource& source) override {
    const std::string label = "render program '" + source.name + "'";
    if (source.vertex.empty()) return Error(ErrorKind::kInvalid, label, "vertex shader", "the source is empty");
    if (source.fragment.empty()) return Error(ErrorKind::kInvalid, label, "fragment shader", "the source is empty");
    ProgramInfo info;
    info.uses_normals = mentions(source, "a_normal");
    info.uses_uvs = mentions(source, "a_uv");
    info.uses_colors = mentions(source, "a_color");
    info.uses_texture = mentions(source, "u_texture");
    info.uses_joints = mentions(source, "a_joints");
    info.uses_weights = mentions(source, "a_weights");
    info.uses_bones = mentions(source, "u_bones");
    return info;
  }
  void destroy_program(std::uint32_t) override {}

  Status clear(const ClearParams& params) override {
    if (params.clear_color) clear_color_ = params.color;
    return Ok{};
  }
  Status draw(const DrawCommand&, const MeshInfo&) override { return Ok{}; }
  Result<cv::Mat> read_pixels(PixelFormat format) override {
    const Eigen::Vector4f& c = clear_color_;
    if (format == PixelFormat::kBgr) {
      return cv::Mat(size_.height, size_.width, CV_8UC3, cv::Scalar(to_byte(c[2]), to_byte(c[1]), to_byte(c[0])));
    }
    return cv::Mat(size_.height, size_.width, CV_8UC4, cv::Scalar(to_byte(c[2]), to_byte(c[1]), to_byte(c[0]), to_byte(c[3])));
  }

  // The formula of program.h, in float, in the GLSL's order: S = sum_k w_k * B[j_k], then S * (p, 1).
  Result<VertexPositions> skin_positions(std::uint32_t slot, const MeshInfo&, const std::vector<Eigen::Matrix4f>& bones) override {
    const NullSkin& skin = skins_[slot];
    VertexPositions out(skin.positions.rows(), 3);
    for (Eigen::Index i = 0; i < skin.positions.rows(); ++i) {
      Eigen::Matrix4f s = Eigen::Matrix4f::Zero();
      for (int k = 0; k < 4; ++k) s += skin.weights(i, k) * bones[skin.joints(i, k)];
      const Eigen::Vector4f p(skin.positions(i, 0), skin.positions(i, 1), skin.positions(i, 2), 1.0f);
      out.row(i) = (s * p).head<3>().transpose();
    }
    return out;
  }

  Status swap_buffers() override { return Ok{}; }
  void poll_events(double) override {}
  bool should_close() const override { return should_close_; }
  void set_should_close(bool value) override { should_close_ = value; }
  bool key_pressed(Key) override { return false; }
  void* native_window() const override { return nullptr; }

 private:
  Size size_;
  std::vector<NullSkin> skins_;                            // per mesh slot
  Eigen::Vector4f clear_color_ = Eigen::Vector4f::Zero();  // nothing cleared yet: transparent black
  bool should_close_ = false;
};

}  // namespace

std::unique_ptr<BackendImpl> make_null_backend(const DeviceOptions& options) { return std::make_unique<NullBackend>(options); }

}  // namespace avateer::render::detail
