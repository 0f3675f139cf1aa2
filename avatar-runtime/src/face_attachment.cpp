// The live face on an avatar (face_attachment.h): Algorithm 2, the placement rule, the texture
// pairing and the face's GPU mesh.
#include "avateer/avatar_runtime/face_attachment.h"

#include "avateer/avatar_runtime/skinning.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <deque>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>

namespace avateer::avatar {
namespace {

constexpr const char* kCreateSource = "FaceAttachment";
constexpr const char* kLocalSource = "FaceAttachment::set_local_face";
// head_clearance: the face's central part (this fraction of its width) and the margin in front of
// the head (this fraction of the face's height).
constexpr double kCentralFraction = 0.6;
constexpr float kClearanceMargin = 0.02f;

// The face program: positions, normals and texture coordinates (see the header).
constexpr const char* kFaceVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_mvp;
uniform mat3 u_normal_matrix;
out vec3 v_normal;
out vec2 v_uv;
void main() {
  v_normal = u_normal_matrix * a_normal;
  v_uv = a_uv;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

constexpr const char* kFaceFragmentHead = R"(#version 330 core
in vec3 v_normal;
in vec2 v_uv;
uniform vec4 u_color;
uniform sampler2D u_texture;
out vec4 frag_color;
)";

constexpr const char* kFaceFragmentUnlit = R"(void main() {
  frag_color = u_color * texture(u_texture, v_uv);
}
)";

// Render's Lambert term times the texture. Two-sided, |n.l|: a face seen from behind (a turned
// head) is lit like its front; one-sided, max(n.l, 0), as the built-in Lambert program.
constexpr const char* kFaceFragmentLit = R"(void main() {
  vec3 n = normalize(v_normal);
  float k = kAmbient + (1.0 - kAmbient) * FACING(dot(n, kLight));
  vec4 base = u_color * texture(u_texture, v_uv);
  frag_color = vec4(base.rgb * k, base.a);
}
)";

render::ProgramSource face_program_source(const FaceAttachmentOptions& o) {
  std::string fragment = kFaceFragmentHead;
  if (o.lit) {
    const auto& l = render::kLambertLightDirectionEye;
    fragment += cv::format("const vec3 kLight = vec3(%.9g, %.9g, %.9g);\nconst float kAmbient = %.9g;\n", static_cast<double>(l[0]),
                           static_cast<double>(l[1]), static_cast<double>(l[2]), static_cast<double>(render::kLambertAmbient));
    fragment += o.two_sided ? "#define FACING(d) abs(d)\n" : "#define FACING(d) max(d, 0.0)\n";
    fragment += kFaceFragmentLit;
  } else {
    fragment += kFaceFragmentUnlit;
  }
  return {o.lit ? (o.two_sided ? "avatar_face_lit" : "avatar_face_lit_one_sided") : "avatar_face_unlit", kFaceVertex, fragment};
}

Eigen::Matrix3f nearest_rotation(const Eigen::Matrix3f& m) {
  Eigen::JacobiSVD<Eigen::Matrix3f> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3f r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3f u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  return r;
}

float units_in_metres(const std::string& units) {
  if (units == "cm") return 0.01f;
  if (units == "mm") return 0.001f;
  return 1.0f;
}

std::string frame_source(const char* kind, const std::string& user, std::uint64_t sequence) {
  return std::string(kind) + " " + user + " #" + std::to_string(sequence);
}

// Algorithm 2's texture coordinates (N x 2, v up) in render's convention: (u, 1 - v).
render::VertexUvs texcoords_v_down(const Eigen::MatrixX2d& texcoords) {
  render::VertexUvs uvs(texcoords.rows(), 2);
  uvs.col(0) = texcoords.col(0).cast<float>();
  uvs.col(1) = (1.0 - texcoords.col(1).array()).cast<float>().matrix();
  return uvs;
}

// set_local_face's check of one of the face's matrices: n rows of finite numbers.
template <class M>
Status check_local_rows(const M& m, Eigen::Index n, const std::string& field) {
  if (m.rows() != n) {
    return Error(ErrorKind::kInvalid, kLocalSource, field,
                 "expected " + std::to_string(n) + " rows (one per template vertex), found " + std::to_string(m.rows()));
  }
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (!m.row(i).allFinite()) return Error(ErrorKind::kInvalid, kLocalSource, field + "[" + std::to_string(i) + "]", "expected finite numbers");
  }
  return Ok{};
}

}  // namespace

float avatar_head_height(const Avatar& avatar) {
  if (avatar.bind_bounds.isEmpty()) return 0.0f;
  return avatar.bind_bounds.max().y() - avatar.chin_anchor_bind(1, 3);
}

float face_scale(const Avatar& avatar, const face::FaceTemplate& t, const FaceAttachmentOptions& options) {
  const float head = avatar_head_height(avatar);
  float face_height = 0;
  if (t.neutral.rows() > 0) face_height = static_cast<float>(t.neutral.col(1).maxCoeff() - t.neutral.col(1).minCoeff());
  if (head > 0 && face_height > 0 && std::isfinite(head)) return options.face_height_fraction * head / face_height;
  return units_in_metres(t.manifest.units);
}

float head_clearance(const Avatar& avatar, const face::FaceTemplate& t, const FaceAttachmentOptions& options) {
  if (!avatar.head_node || t.neutral.rows() == 0 || !t.manifest.chin_anchor || *t.manifest.chin_anchor >= t.neutral.rows()) return 0.0f;
  // The neutral face placed at the bind pose without clearance: its central part.
  const AvatarPose bind = bind_pose(avatar);
  const FacePlacement placed = face_placement(avatar, bind, t, options, 0.0f);
  const Eigen::Vector3d lo = t.neutral.colwise().minCoeff(), hi = t.neutral.colwise().maxCoeff();
  const double width = hi.x() - lo.x(), height = hi.y() - lo.y(), mid = (lo.x() + hi.x()) / 2;
  std::vector<Eigen::Vector3f> face;
  Eigen::AlignedBox2f footprint;
  footprint.setEmpty();
  for (Eigen::Index i = 0; i < t.neutral.rows(); ++i) {
    if (std::abs(t.neutral(i, 0) - mid) >= kCentralFraction / 2 * width) continue;
    const Eigen::Vector3f p = (placed.template_to_avatar * t.neutral.row(i).transpose().cast<float>().homogeneous()).head<3>();
    face.push_back(p);
    footprint.extend(p.head<2>());
  }
  // Which nodes are the head or below it.
  const auto& nodes = avatar.document.nodes;
  std::vector<char> under(nodes.size(), 0);
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    for (std::optional<std::size_t> m = n; m && *m < nodes.size(); m = nodes[*m].parent) {
      if (*m == *avatar.head_node) {
        under[n] = 1;
        break;
      }
    }
  }
  // Each head vertex over the central part must end up behind the face vertex nearest to it in x-y
  // (within a cell of 5% of the face's height), by the margin.
  const float s = placed.scale, margin = kClearanceMargin * static_cast<float>(height) * s;
  const float cell = 0.05f * static_cast<float>(height) * s;
  float clearance = 0.0f;
  for (const SkinnedPart& part : avatar.parts) {
    const gltf::Vectors3 p = skin_positions(part, part_joint_matrices(bind, part));
    const std::vector<std::size_t>* joints =
        part.skin && *part.skin < avatar.document.skins.size() ? &avatar.document.skins[*part.skin].joints : nullptr;
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
      std::size_t node = part.node;
      if (joints) {
        Eigen::Index k = 0;
        part.weights.row(i).maxCoeff(&k);
        const std::size_t j = part.joints(i, k);
        if (j >= joints->size()) continue;
        node = (*joints)[j];
      }
      if (node >= under.size() || !under[node]) continue;
      const Eigen::Vector2f xy(p(i, 0), p(i, 1));
      if (!footprint.contains(xy)) continue;
      float best = cell * cell;
      const Eigen::Vector3f* nearest = nullptr;
      for (const Eigen::Vector3f& f : face) {
        const float d = (f.head<2>() - xy).squaredNorm();
        if (d < best) {
          best = d;
          nearest = &f;
        }
      }
      if (nearest) clearance = std::max(clearance, p(i, 2) + margin - nearest->z());
    }
  }
  return clearance;
}

FacePlacement face_placement(const Avatar& avatar, const AvatarPose& pose, const face::FaceTemplate& t, const FaceAttachmentOptions& options,
                             float clearance) {
  FacePlacement out;
  out.scale = face_scale(avatar, t, options);
  Eigen::Vector3f anchor = Eigen::Vector3f::Zero();
  if (t.manifest.chin_anchor && *t.manifest.chin_anchor < t.neutral.rows()) {
    anchor = t.neutral.row(static_cast<Eigen::Index>(*t.manifest.chin_anchor)).transpose().cast<float>();
  }
  const Eigen::Matrix3f r =
      nearest_rotation(pose.chin_anchor.topLeftCorner<3, 3>()) * nearest_rotation(avatar.chin_anchor_bind.topLeftCorner<3, 3>()).transpose();
  const Eigen::Vector3f at = pose.chin_anchor.topRightCorner<3, 1>() + (options.forward_offset + clearance) * (r * Eigen::Vector3f::UnitZ());
  out.template_to_avatar.setIdentity();
  out.template_to_avatar.topLeftCorner<3, 3>() = r * out.scale;
  out.template_to_avatar.topRightCorner<3, 1>() = at - r * (out.scale * anchor);
  return out;
}

struct FaceAttachment::State {
  std::shared_ptr<const face::FaceTemplate> tmpl;
  FaceAttachmentOptions options;
  std::vector<std::uint32_t> indices;

  // CPU side.
  std::optional<face::ReconstructedFace> face;  // the last good reconstruction
  bool visible = false;
  std::uint64_t face_sequence = 0;
  struct Remembered {
    std::uint64_t sequence = 0;
    render::VertexUvs uvs;  // v down
  };
  std::deque<Remembered> history;
  render::VertexUvs uvs;                                     // in use with `texture`
  cv::Mat texture;                                           // BGR, in use
  std::optional<std::pair<std::uint64_t, cv::Mat>> pending;  // a texture waiting for its face frame
  bool texture_dirty = false, uvs_dirty = false;

  // GPU side, on `device`.
  render::Device* device = nullptr;
  render::MeshHandle mesh;
  render::TextureHandle gpu_texture;
  render::ProgramHandle program;
  bool gpu_textured = false;  // the GPU texture is a frame (not the plain colour)
  render::VertexPositions positions;

  const Avatar* clearance_avatar = nullptr;  // the avatar `clearance_value` is for
  float clearance_value = 0;

  void use_texture(cv::Mat image, const render::VertexUvs& with) {
    texture = std::move(image);
    uvs = with;
    texture_dirty = uvs_dirty = true;
  }
};

FaceAttachment::FaceAttachment(std::unique_ptr<State> state) : state_(std::move(state)) {}
FaceAttachment::~FaceAttachment() = default;
FaceAttachment::FaceAttachment(FaceAttachment&&) noexcept = default;
FaceAttachment& FaceAttachment::operator=(FaceAttachment&&) noexcept = default;

Result<FaceAttachment> FaceAttachment::create(std::shared_ptr<const face::FaceTemplate> t, FaceAttachmentOptions options) {
  if (!t) return Error(ErrorKind::kInvalid, kCreateSource, "template", "expected a template, found none");
  if (Status v = face::validate(*t); !v) return v.error().with_source(kCreateSource);
  if (!t->manifest.chin_anchor) return Error(ErrorKind::kInvalid, kCreateSource, "manifest.chin_anchor", "the template has no chin anchor");
  if (t->triangles.rows() == 0) return Error(ErrorKind::kInvalid, kCreateSource, "triangles", "the template has no triangles");
  if (!(options.face_height_fraction > 0) || !std::isfinite(options.face_height_fraction)) {
    return Error(ErrorKind::kInvalid, kCreateSource, "options.face_height_fraction",
                 "expected > 0, found " + std::to_string(options.face_height_fraction));
  }
  auto s = std::make_unique<State>();
  s->indices.reserve(static_cast<std::size_t>(t->triangles.size()));
  for (Eigen::Index f = 0; f < t->triangles.rows(); ++f) {
    for (int k = 0; k < 3; ++k) s->indices.push_back(static_cast<std::uint32_t>(t->triangles(f, k)));
  }
  s->tmpl = std::move(t);
  s->options = options;
  s->options.texcoord_history = std::max<std::size_t>(s->options.texcoord_history, 1);
  return FaceAttachment(std::move(s));
}

Status FaceAttachment::set_face(const schema::FaceFrame& frame) {
  State& s = *state_;
  if (frame.landmarks.rows() == 0) {
    s.visible = false;
    return Ok{};
  }
  auto r = face::reconstruct_face(frame.landmarks, frame.image_width, frame.image_height, *s.tmpl);
  if (!r) return r.error().with_source(frame_source("FaceFrame", frame.user, frame.sequence));
  const render::VertexUvs uvs = texcoords_v_down(r->texcoords);
  s.face = std::move(r).value();
  s.visible = true;
  s.face_sequence = frame.sequence;
  s.history.push_back({frame.sequence, uvs});
  while (s.history.size() > s.options.texcoord_history) s.history.pop_front();
  if (s.pending) {
    if (s.pending->first == frame.sequence) {
      s.use_texture(std::move(s.pending->second), uvs);
      s.pending.reset();
    } else if (frame.sequence > s.pending->first + 1) {
      s.use_texture(std::move(s.pending->second), uvs);  // its frame never came: the newest coordinates
      s.pending.reset();
    }
  }
  if (s.texture.empty()) {
    s.uvs = uvs;  // before any texture: coordinates follow the face (drawn in one colour anyway)
    s.uvs_dirty = true;
  }
  return Ok{};
}

Status FaceAttachment::set_texture(const schema::TextureFrame& frame) {
  State& s = *state_;
  cv::Mat image;
  try {
    if (!frame.jpeg.empty())
      image = cv::imdecode(cv::Mat(1, static_cast<int>(frame.jpeg.size()), CV_8UC1, const_cast<std::uint8_t*>(frame.jpeg.data())), cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty() || image.type() != CV_8UC3) {
    return Error(ErrorKind::kParse, frame_source("TextureFrame", frame.user, frame.face_sequence), "jpeg",
                 "not a JPEG image OpenCV can decode (" + std::to_string(frame.jpeg.size()) + " bytes)");
  }
  for (auto it = s.history.rbegin(); it != s.history.rend(); ++it) {
    if (it->sequence == frame.face_sequence) {
      s.use_texture(std::move(image), it->uvs);
      s.pending.reset();
      return Ok{};
    }
  }
  s.pending.emplace(frame.face_sequence, std::move(image));
  return Ok{};
}

Status FaceAttachment::set_local_face(const face::ReconstructedFace& face, const cv::Mat& image) {
  State& s = *state_;
  const Eigen::Index n = s.tmpl->vertex_count();
  if (Status v = check_local_rows(face.vertices, n, "face.vertices"); !v) return v;
  if (Status v = check_local_rows(face.texcoords, n, "face.texcoords"); !v) return v;
  if (image.empty() || image.type() != CV_8UC3) {
    return Error(ErrorKind::kInvalid, kLocalSource, "image",
                 "expected a non-empty BGR image (CV_8UC3), found " +
                     (image.empty() ? std::string("an empty one") : "OpenCV type " + std::to_string(image.type())));
  }
  s.face = face;
  s.visible = true;
  s.pending.reset();
  s.use_texture(image.clone(), texcoords_v_down(face.texcoords));
  return Ok{};
}

void FaceAttachment::hide() { state_->visible = false; }

bool FaceAttachment::visible() const { return state_->visible && state_->face.has_value(); }
const face::ReconstructedFace* FaceAttachment::reconstructed() const { return state_->face ? &*state_->face : nullptr; }
const cv::Mat& FaceAttachment::texture_image() const { return state_->texture; }
const render::VertexUvs& FaceAttachment::texcoords() const { return state_->uvs; }
const face::FaceTemplate& FaceAttachment::face_template() const { return *state_->tmpl; }
const FaceAttachmentOptions& FaceAttachment::options() const { return state_->options; }

float FaceAttachment::clearance(const Avatar& avatar) {
  State& s = *state_;
  if (!s.options.fit_to_head) return 0.0f;
  if (s.clearance_avatar != &avatar) {
    s.clearance_value = head_clearance(avatar, *s.tmpl, s.options);
    s.clearance_avatar = &avatar;
  }
  return s.clearance_value;
}

render::VertexPositions FaceAttachment::placed_vertices(const FacePlacement& placement) const {
  if (!visible()) return {};
  const Eigen::MatrixX3d& v = state_->face->vertices;
  render::VertexPositions out(v.rows(), 3);
  const Eigen::Matrix3f a = placement.template_to_avatar.topLeftCorner<3, 3>();
  const Eigen::Vector3f b = placement.template_to_avatar.topRightCorner<3, 1>();
  for (Eigen::Index i = 0; i < v.rows(); ++i) out.row(i) = (a * v.row(i).transpose().cast<float>() + b).transpose();
  return out;
}

void FaceAttachment::release(render::Device& device) {
  State& s = *state_;
  if (s.device != &device) return;
  if (device.alive(s.mesh)) (void)device.destroy(s.mesh);
  if (device.alive(s.gpu_texture)) (void)device.destroy(s.gpu_texture);
  if (device.alive(s.program)) (void)device.destroy(s.program);
  s.mesh = {};
  s.gpu_texture = {};
  s.program = {};
  s.device = nullptr;
}

Status FaceAttachment::draw(render::Device& device, const FacePlacement& placement, const Eigen::Matrix4f& model, const Eigen::Matrix4f& view,
                            const Eigen::Matrix4f& projection) {
  State& s = *state_;
  if (!visible()) return Ok{};
  if (s.device != &device) {  // first draw on this Device: nothing of ours lives there yet
    s.device = &device;
    s.mesh = {};
    s.gpu_texture = {};
    s.program = {};
  }
  const Eigen::Index n = s.tmpl->vertex_count();
  s.positions = placed_vertices(placement);
  const render::VertexNormals normals = render::compute_vertex_normals(s.positions, s.indices);
  if (!device.alive(s.program)) {
    auto p = device.create_program(face_program_source(s.options));
    if (!p) return p.error();
    s.program = *p;
  }
  if (!device.alive(s.mesh)) {
    render::MeshData m;
    m.positions = s.positions;
    m.normals = normals;
    m.uvs = s.uvs.rows() == n ? s.uvs : render::VertexUvs::Zero(n, 2);
    m.indices = s.indices;
    auto made = device.create_mesh(m);
    if (!made) return made.error();
    s.mesh = *made;
    s.uvs_dirty = false;
  } else {
    if (Status u = device.update_positions(s.mesh, s.positions); !u) return u.error();
    if (Status u = device.update_normals(s.mesh, normals); !u) return u.error();
  }
  if (s.uvs_dirty && s.uvs.rows() == n) {
    if (Status u = device.update_uvs(s.mesh, s.uvs); !u) return u.error();
    s.uvs_dirty = false;
  }
  if (!device.alive(s.gpu_texture) || s.texture_dirty) {
    const bool have = !s.texture.empty();
    const cv::Mat image = have ? s.texture : cv::Mat(1, 1, CV_8UC3, cv::Scalar(255, 255, 255));
    if (device.alive(s.gpu_texture)) {
      if (Status u = device.update_texture(s.gpu_texture, image); !u) return u.error();
    } else {
      auto t = device.create_texture(image);
      if (!t) return t.error();
      s.gpu_texture = *t;
    }
    s.gpu_textured = have;
    s.texture_dirty = false;
  }
  render::DrawParams p;
  p.model_view = view * model;
  p.mvp = projection * p.model_view;
  p.texture = s.gpu_texture;
  p.color = s.gpu_textured ? Eigen::Vector4f::Ones() : s.options.untextured_color;
  return device.draw(s.mesh, s.program, p);
}

}  // namespace avateer::avatar
