// FaceFrame <-> face_frame.fbs, TextureFrame <-> texture_frame.fbs
#include "avateer/data_schema/landmark_packing.h"
#include "face_frame_generated.h"
#include "texture_frame_generated.h"
#include "wire_common.h"

namespace avateer::schema {
namespace {

using namespace detail;

constexpr int kMaxImageSide = 1 << 20;
constexpr std::size_t kMaxWeights = 4096;

Status check_face(const FaceFrame& f, const std::string& source) {
  if (Status s = check_user(f.user); !s) return s.error().with_source(source);
  if (f.image_width < 1 || f.image_width > kMaxImageSide || f.image_height < 1 || f.image_height > kMaxImageSide) {
    return wire_invalid(source, "image_width/image_height",
                        "expected 1..1048576, found " + std::to_string(f.image_width) + " x " + std::to_string(f.image_height));
  }
  if (!is_valid_id(f.template_id)) return wire_invalid(source, "template_id", "\"" + f.template_id + "\" is not a valid id");
  if (!f.visible.empty() && f.visible.size() != static_cast<std::size_t>(f.landmarks.rows())) {
    return wire_invalid(source, "landmarks.visible",
                        "expected none or " + std::to_string(f.landmarks.rows()) + " flags, found " + std::to_string(f.visible.size()));
  }
  if (f.head_pose) {
    const HeadPose& p = *f.head_pose;
    if (!p.rotation.coeffs().allFinite() || std::abs(p.rotation.norm() - 1.0f) > 1e-3f)
      return wire_invalid(source, "head_pose.rotation", "expected a unit quaternion (|q| = 1 within 1e-3)");
    if (!p.translation.allFinite() || p.translation.cwiseAbs().maxCoeff() > 1e4f)
      return wire_invalid(source, "head_pose.translation", "not finite or beyond 10 km");
  }
  if (f.weights.size() > kMaxWeights) return Error(ErrorKind::kTooLarge, source, "weights", "more than 4096 weights");
  for (std::size_t i = 0; i < f.weights.size(); ++i) {
    const std::string fw = "weights[" + std::to_string(i) + "]";
    if (!is_valid_blendshape_name(f.weights[i].name)) return wire_invalid(source, fw + ".name", "not a valid blendshape name");
    if (!std::isfinite(f.weights[i].value) || std::abs(f.weights[i].value) > 100)
      return wire_invalid(source, fw + ".value", "expected a finite weight within [-100, 100]");
  }
  if (f.fit_quality && (!std::isfinite(*f.fit_quality) || *f.fit_quality < 0 || *f.fit_quality > 1)) {
    return wire_invalid(source, "fit_quality", "expected 0..1");
  }
  if (f.media_time_ns && *f.media_time_ns < 0)
    return wire_invalid(source, "media_time_ns", "expected >= 0, found " + std::to_string(*f.media_time_ns));
  if (f.landmarks.rows() == 0) {  // a frame without a face (wire.h)
    if (f.head_pose || !f.weights.empty())
      return wire_invalid(source, "landmarks", "a frame without landmarks (no face) carries no head pose or weights");
    if (f.fit_quality && *f.fit_quality != 0.0f)
      return wire_invalid(source, "fit_quality", "a frame without landmarks (no face) must have fit quality 0");
  }
  return Ok{};
}

std::vector<std::uint8_t> pack_bits(const std::vector<bool>& v) {
  std::vector<std::uint8_t> out((v.size() + 7) / 8, 0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i]) out[i / 8] |= static_cast<std::uint8_t>(1u << (i % 8));
  }
  return out;
}

}  // namespace

bool FaceFrame::operator==(const FaceFrame& o) const {
  return user == o.user && sequence == o.sequence && capture_time_ns == o.capture_time_ns && image_width == o.image_width &&
         image_height == o.image_height && template_id == o.template_id && landmarks.rows() == o.landmarks.rows() && landmarks == o.landmarks &&
         visible == o.visible && head_pose == o.head_pose && weights == o.weights && fit_quality == o.fit_quality && media_time_ns == o.media_time_ns;
}

Result<std::vector<std::uint8_t>> encode_face_frame(const FaceFrame& f, const FaceEncodeOptions& options) {
  if (Status s = check_face(f, ""); !s) return s.error();
  // A frame without a face has no landmarks table (wire.md); every other field is as usual.
  std::optional<PackedLandmarks> packed;
  if (f.landmarks.rows() > 0) {
    auto p = pack_landmarks(f.landmarks, options.max_rms_px);
    if (!p) return p.error();
    packed = std::move(p).value();
  }
  flatbuffers::FlatBufferBuilder fbb(256 + (packed ? packed->data.size() : 0));
  const auto user = fbb.CreateString(f.user);
  const auto tid = fbb.CreateString(f.template_id);
  flatbuffers::Offset<wire::PackedLandmarks> landmarks;
  if (packed) {
    const auto data = fbb.CreateVector(packed->data);
    flatbuffers::Offset<flatbuffers::Vector<std::uint8_t>> vis;
    bool all_visible = true;
    for (bool b : f.visible) all_visible = all_visible && b;
    if (!all_visible) vis = fbb.CreateVector(pack_bits(f.visible));
    wire::PackedLandmarksBuilder lb(fbb);
    lb.add_count(packed->count);
    lb.add_origin_x(packed->origin_x);
    lb.add_origin_y(packed->origin_y);
    lb.add_extent_x(packed->extent_x);
    lb.add_extent_y(packed->extent_y);
    lb.add_bits_x(packed->bits_x);
    lb.add_bits_y(packed->bits_y);
    if (packed->coding != LandmarkCoding::kFixed) {
      lb.add_coding(static_cast<std::uint8_t>(packed->coding));
      lb.add_rice_k_x(packed->rice_k_x);
      lb.add_rice_k_y(packed->rice_k_y);
    }
    lb.add_data(data);
    if (!all_visible) lb.add_visible(vis);
    landmarks = lb.Finish();
  }
  flatbuffers::Offset<flatbuffers::Vector<flatbuffers::Offset<wire::Weight>>> weights;
  if (!f.weights.empty()) {
    std::vector<flatbuffers::Offset<wire::Weight>> ws;
    for (const NamedWeight& w : f.weights) ws.push_back(wire::CreateWeight(fbb, fbb.CreateString(w.name), w.value));
    weights = fbb.CreateVector(ws);
  }
  wire::FaceFrameBuilder b(fbb);
  b.add_schema_version(!packed || packed->coding == LandmarkCoding::kFixed ? kWireVersion : kFaceFrameCodedVersion);
  b.add_user(user);
  b.add_sequence(f.sequence);
  b.add_capture_time_ns(f.capture_time_ns);
  b.add_image_width(static_cast<std::uint32_t>(f.image_width));
  b.add_image_height(static_cast<std::uint32_t>(f.image_height));
  b.add_template_id(tid);
  if (packed) b.add_landmarks(landmarks);
  wire::HeadPose pose;
  if (f.head_pose) {
    const auto& q = f.head_pose->rotation;
    const auto& t = f.head_pose->translation;
    pose = wire::HeadPose(wire::Quat(q.w(), q.x(), q.y(), q.z()), wire::Vec3(t.x(), t.y(), t.z()));
    b.add_head_pose(&pose);
  }
  if (!f.weights.empty()) b.add_weights(weights);
  if (f.fit_quality || !packed) b.add_fit_quality(f.fit_quality.value_or(0.0f));
  if (f.media_time_ns) b.add_media_time_ns(*f.media_time_ns);
  fbb.Finish(b.Finish(), wire::FaceFrameIdentifier());
  return release(fbb);
}

Result<FaceFrame> decode_face_frame(std::span<const std::uint8_t> input, const std::string& source) {
  std::vector<std::uint64_t> storage;
  const std::span<const std::uint8_t> bytes = aligned(input, storage);
  auto root = verify_message<wire::FaceFrame>(bytes, source, wire::FaceFrameIdentifier(), "FaceFrame");
  if (!root) return root.error();
  const wire::FaceFrame* m = *root;
  const std::uint16_t version = m->schema_version();
  if (version != kFaceFrameCodedVersion) {
    if (Status s = check_version(version, source); !s) return s.error();
  }
  if (Status s = check_user(m->user(), source); !s) return s.error();
  if (!m->template_id()) return wire_invalid(source, "template_id", "missing");
  if (m->landmarks() && m->landmarks()->coding() != 0 && version != kFaceFrameCodedVersion) {
    return wire_invalid(source, "landmarks.coding", "a delta-Rice coding needs schema_version 2, found " + std::to_string(version));
  }
  FaceFrame f;
  f.user = m->user()->str();
  f.sequence = m->sequence();
  f.capture_time_ns = m->capture_time_ns();
  if (m->media_time_ns()) {
    if (*m->media_time_ns() < 0) return wire_invalid(source, "media_time_ns", "expected >= 0, found " + std::to_string(*m->media_time_ns()));
    f.media_time_ns = *m->media_time_ns();
  }
  if (m->image_width() > static_cast<std::uint32_t>(kMaxImageSide) || m->image_height() > static_cast<std::uint32_t>(kMaxImageSide)) {
    return wire_invalid(source, "image_width/image_height", "beyond 1048576");
  }
  f.image_width = static_cast<int>(m->image_width());
  f.image_height = static_cast<int>(m->image_height());
  f.template_id = m->template_id()->str();
  if (const wire::PackedLandmarks* pl = m->landmarks()) {
    PackedLandmarks p;
    p.count = pl->count();
    p.origin_x = pl->origin_x();
    p.origin_y = pl->origin_y();
    p.extent_x = pl->extent_x();
    p.extent_y = pl->extent_y();
    p.bits_x = pl->bits_x();
    p.bits_y = pl->bits_y();
    p.coding = static_cast<LandmarkCoding>(pl->coding());  // unpack_landmarks() refuses unknown codings
    p.rice_k_x = pl->rice_k_x();
    p.rice_k_y = pl->rice_k_y();
    if (pl->data()) p.data.assign(pl->data()->begin(), pl->data()->end());
    auto points = unpack_landmarks(p);
    if (!points) return points.error().with_source(source);
    f.landmarks = std::move(points).value();
    if (const auto* vis = pl->visible()) {
      if (vis->size() != (p.count + 7) / 8) {
        return wire_invalid(source, "landmarks.visible",
                            "expected " + std::to_string((p.count + 7) / 8) + " bytes, found " + std::to_string(vis->size()));
      }
      f.visible.resize(p.count);
      for (std::uint32_t i = 0; i < p.count; ++i) f.visible[i] = (vis->Get(i / 8) >> (i % 8)) & 1u;
    }
  } else {  // a frame without a face (wire.md): check_face below holds it to its rule
    f.landmarks.resize(0, 2);
  }
  if (const wire::HeadPose* hp = m->head_pose()) {
    HeadPose pose;
    pose.rotation = Eigen::Quaternionf(hp->rotation().w(), hp->rotation().x(), hp->rotation().y(), hp->rotation().z());
    pose.translation = {hp->translation().x(), hp->translation().y(), hp->translation().z()};
    f.head_pose = pose;
  }
  if (const auto* ws = m->weights()) {
    if (ws->size() > kMaxWeights) return Error(ErrorKind::kTooLarge, source, "weights", "more than 4096 weights");
    for (flatbuffers::uoffset_t i = 0; i < ws->size(); ++i) {
      const wire::Weight* w = ws->Get(i);
      if (!w->name()) return wire_invalid(source, "weights[" + std::to_string(i) + "].name", "missing");
      f.weights.push_back({w->name()->str(), w->value()});
    }
  }
  if (m->fit_quality())
    f.fit_quality = *m->fit_quality();
  else if (!m->landmarks())
    f.fit_quality = 0.0f;  // no face: quality 0, absent or not
  if (Status s = check_face(f, source); !s) return s.error();
  return f;
}

Result<std::vector<std::uint8_t>> encode_texture_frame(const TextureFrame& f) {
  if (Status s = check_user(f.user); !s) return s.error();
  if (f.jpeg.size() < 4 || f.jpeg[0] != 0xFF || f.jpeg[1] != 0xD8) return wire_invalid("", "jpeg", "not a JPEG (expected it to start with FF D8)");
  if (f.jpeg.size() > kMaxMessageBytes - 1024) return Error(ErrorKind::kTooLarge, "", "jpeg", "the JPEG exceeds the message size limit");
  flatbuffers::FlatBufferBuilder fbb(f.jpeg.size() + 128);
  const auto user = fbb.CreateString(f.user);
  const auto jpeg = fbb.CreateVector(f.jpeg);
  wire::TextureFrameBuilder b(fbb);
  b.add_schema_version(kWireVersion);
  b.add_user(user);
  b.add_face_sequence(f.face_sequence);
  b.add_jpeg(jpeg);
  fbb.Finish(b.Finish(), wire::TextureFrameIdentifier());
  return release(fbb);
}

Result<TextureFrame> decode_texture_frame(std::span<const std::uint8_t> input, const std::string& source) {
  std::vector<std::uint64_t> storage;
  const std::span<const std::uint8_t> bytes = aligned(input, storage);
  auto root = verify_message<wire::TextureFrame>(bytes, source, wire::TextureFrameIdentifier(), "TextureFrame");
  if (!root) return root.error();
  const wire::TextureFrame* m = *root;
  if (Status s = check_version(m->schema_version(), source); !s) return s.error();
  if (Status s = check_user(m->user(), source); !s) return s.error();
  const auto* jpeg = m->jpeg();
  if (!jpeg || jpeg->size() < 4 || jpeg->Get(0) != 0xFF || jpeg->Get(1) != 0xD8) {
    return wire_invalid(source, "jpeg", "missing, or not a JPEG (expected it to start with FF D8)");
  }
  TextureFrame f;
  f.user = m->user()->str();
  f.face_sequence = m->face_sequence();
  f.jpeg.assign(jpeg->begin(), jpeg->end());
  return f;
}

}  // namespace avateer::schema
