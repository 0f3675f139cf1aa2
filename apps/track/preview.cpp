// avateer-track's preview: the frame with its landmarks (left) and Algorithm 2's face (right),
// drawn through render/ and avatar-runtime's FaceAttachment (see preview.h). The landmark meshes
// are made once at open() at their final sizes and updated in place each frame.
#include "preview.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "avateer/avatar_runtime/face_attachment.h"
#include "avateer/render/camera.h"
#include "avateer/render/device.h"

namespace avateer::apps {
namespace {

constexpr const char* kOpenSource = "apps::TrackPreview::open";
constexpr const char* kShowSource = "apps::TrackPreview::show";
constexpr const char* kReadSource = "apps::TrackPreview::read_pixels";

// avateer-template preview's framing: 25 degrees of vertical field of view, 5% to spare.
constexpr double kFaceFovyDeg = 25.0;
constexpr double kFaceFramingMargin = 1.05;
// The status bar: its band (BGRA bytes, translucent so the frame shows through) and text.
constexpr int kStatusBandGray = 20;
constexpr int kStatusBandAlpha = 170;
constexpr double kStatusFontScale = 0.45;
constexpr int kStatusTextGap = 8;       // pixels between the marker and the text
constexpr int kStatusTextBaseline = 7;  // pixels from the band's bottom to the text's baseline

Eigen::Vector4f rgba(const std::array<float, 4>& c) { return {c[0], c[1], c[2], c[3]}; }
cv::Scalar bgra_bytes(const std::array<float, 4>& c) {
  return cv::Scalar(std::lround(c[2] * 255), std::lround(c[1] * 255), std::lround(c[0] * 255), std::lround(c[3] * 255));
}

// The neutral's bounding box: centre and half diagonal (template units).
struct Framing {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 1;
};

Framing framing_of(const Eigen::MatrixX3d& neutral) {
  const Eigen::Vector3d lo = neutral.colwise().minCoeff(), hi = neutral.colwise().maxCoeff();
  return {(lo + hi) / 2, std::max((hi - lo).norm() / 2, 1e-12)};
}

FaceView face_view(const Framing& f, double aspect) {
  if (!(aspect > 0) || !std::isfinite(aspect)) aspect = 1;
  const double fovy = kFaceFovyDeg * M_PI / 180;
  const double fovx = 2 * std::atan(std::tan(fovy / 2) * aspect);
  const double distance = f.radius / std::sin(std::min(fovy, fovx) / 2) * kFaceFramingMargin;
  FaceView v;
  v.model.topRightCorner<3, 1>() = (-f.centre).cast<float>();
  const float d = static_cast<float>(distance);
  v.view = render::look_at({0, 0, d}, {0, 0, 0}, {0, 1, 0});
  v.projection = render::perspective(static_cast<float>(fovy), static_cast<float>(aspect), d * 0.1f, d * 3);
  return v;
}

render::MeshData points_mesh(Eigen::Index n) {
  render::MeshData m;
  m.positions = render::VertexPositions::Zero(n, 3);
  m.primitive = render::Primitive::kPoints;
  return m;
}

std::string dims(const Eigen::Index rows, const Eigen::Index cols) { return std::to_string(rows) + " x " + std::to_string(cols); }

Status check_rows(const Eigen::MatrixX2d& m, Eigen::Index n, const std::string& field) {
  if (m.rows() != n) {
    return Error(ErrorKind::kInvalid, kShowSource, field,
                 "expected " + dims(n, m.cols()) + " (one row per template vertex), found " + dims(m.rows(), m.cols()));
  }
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (!m.row(i).allFinite()) {
      return Error(ErrorKind::kInvalid, kShowSource, field + "[" + std::to_string(i) + "]", "expected finite numbers");
    }
  }
  return Ok{};
}

}  // namespace

Eigen::Vector2d TrackPreviewLayout::image_to_window(const Eigen::Vector2d& p) const {
  return {image_x + (p.x() + 0.5) * image_scale - 0.5, image_y + (p.y() + 0.5) * image_scale - 0.5};
}

TrackPreviewLayout track_preview_layout(int width, int height, int image_width, int image_height) {
  if (width < 2 || height < 1 || image_width < 1 || image_height < 1) return {};
  TrackPreviewLayout l;
  l.left_width = width / 2;
  l.right_width = width - l.left_width;
  l.height = height;
  l.image_scale = std::min(static_cast<double>(l.left_width) / image_width, static_cast<double>(height) / image_height);
  l.image_x = (l.left_width - l.image_scale * image_width) / 2;
  l.image_y = (height - l.image_scale * image_height) / 2;
  return l;
}

FaceView frontal_face_view(const face::FaceTemplate& t, double aspect) { return face_view(framing_of(t.neutral), aspect); }

struct TrackPreview::State {
  explicit State(render::Device d) : device(std::move(d)) {}

  render::Device device;
  bool window = false;
  Eigen::Index vertex_count = 0;
  std::vector<int> ibug68;
  Framing framing;

  // The right half's face: Algorithm 2's face with the frame it was rebuilt from (its own mesh,
  // texture and program on `device`).
  std::optional<avatar::FaceAttachment> face;
  render::TextureHandle frame_texture, status_texture;
  render::MeshHandle quad, points, points68;

  // Per-frame buffers, sized at open() (assignment into them does not allocate).
  render::VertexPositions point_positions, point68_positions;
  cv::Mat status_image;     // BGRA
  std::string status_text;  // what status_image shows
  bool status_found = false;

  // What the last show() left on the GPU, for draw_scene().
  int image_width = 0, image_height = 0;
  bool shown = false, has_landmarks = false;
  bool closed = false;
};

namespace {

// Draws the status bar's band, marker and text into st.status_image (width x rows pixels) and
// uploads it, unless it already shows exactly that.
Status update_status(TrackPreview::State& st, int width, bool found, const std::string& text) {
  const int rows = kStatusBarHeight;
  if (st.status_image.cols == width && st.status_image.rows == rows && st.status_found == found && st.status_text == text) {
    return Ok{};
  }
  try {
    st.status_image.create(rows, width, CV_8UC4);
    st.status_image.setTo(cv::Scalar(kStatusBandGray, kStatusBandGray, kStatusBandGray, kStatusBandAlpha));
    cv::rectangle(st.status_image, cv::Rect(kStatusMarkerOffset, kStatusMarkerOffset, kStatusMarkerSize, kStatusMarkerSize),
                  bgra_bytes(found ? kFoundColor : kLostColor), cv::FILLED);
    std::string ascii = text;
    for (char& c : ascii) {
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
    }
    cv::putText(st.status_image, ascii, cv::Point(kStatusMarkerOffset + kStatusMarkerSize + kStatusTextGap, rows - kStatusTextBaseline),
                cv::FONT_HERSHEY_SIMPLEX, kStatusFontScale, cv::Scalar(255, 255, 255, 255), 1, cv::LINE_AA);
  } catch (const cv::Exception& e) {
    return Error(ErrorKind::kInvalid, kShowSource, "frame.status", std::string("OpenCV could not draw the status bar: ") + e.what());
  }
  if (Status s = st.device.update_texture(st.status_texture, st.status_image); !s) return s;
  st.status_found = found;
  st.status_text = text;
  return Ok{};
}

// Draws everything from what is on the GPU: the background, then (once a frame was shown) the
// left half's frame, points and status bar, and the right half's face.
Status draw_scene(TrackPreview::State& st) {
  render::Device& d = st.device;
  const render::Size fb = d.framebuffer_size();
  d.set_viewport({});
  if (Status s = d.clear({.color = rgba(kTrackBackgroundColor)}); !s) return s;
  if (!st.shown) return Ok{};
  const TrackPreviewLayout l = track_preview_layout(fb.width, fb.height, st.image_width, st.image_height);
  if (l.left_width < 1) return Ok{};  // a minimised window

  // Left half: edge coordinates (x right, y down) to NDC. Overlays ignore and keep the depth.
  d.set_viewport({0, 0, l.left_width, l.height});
  const Eigen::Matrix4f ortho = render::orthographic(0, static_cast<float>(l.left_width), static_cast<float>(l.height), 0, -1, 1);
  const render::ProgramHandle textured = d.builtin_program(render::BuiltinProgram::kTextured);
  const render::ProgramHandle unlit = d.builtin_program(render::BuiltinProgram::kUnlitColor);
  render::DrawParams flat{.depth_test = false, .depth_write = false};

  render::DrawParams frame = flat;
  frame.mvp = ortho * render::quad_to_rect(static_cast<float>(l.image_x), static_cast<float>(l.image_y),
                                           static_cast<float>(l.image_scale * st.image_width), static_cast<float>(l.image_scale * st.image_height));
  frame.texture = st.frame_texture;
  if (Status s = d.draw(st.quad, textured, frame); !s) return s;

  if (st.has_landmarks) {
    // Image pixel-centre coordinates to edge coordinates: e = image_xy + (p + 0.5) s.
    Eigen::Matrix4f image_model = Eigen::Matrix4f::Identity();
    image_model(0, 0) = image_model(1, 1) = static_cast<float>(l.image_scale);
    image_model(0, 3) = static_cast<float>(l.image_x + 0.5 * l.image_scale);
    image_model(1, 3) = static_cast<float>(l.image_y + 0.5 * l.image_scale);
    render::DrawParams points = flat;
    points.mvp = ortho * image_model;
    points.color = rgba(kLandmarkColor);
    points.point_size = kLandmarkPointSize;
    if (Status s = d.draw(st.points, unlit, points); !s) return s;
    if (st.points68.valid()) {
      points.color = rgba(kCorrespondenceColor);
      points.point_size = kCorrespondencePointSize;
      if (Status s = d.draw(st.points68, unlit, points); !s) return s;
    }
  }

  render::DrawParams status = flat;
  status.mvp = ortho * render::quad_to_rect(0, 0, static_cast<float>(st.status_image.cols), static_cast<float>(st.status_image.rows));
  status.texture = st.status_texture;
  status.blend = true;
  if (Status s = d.draw(st.quad, textured, status); !s) return s;

  // Right half: the face from the frontal camera, depth-tested, in template space (the identity
  // placement).
  if (st.face->visible() && l.right_width > 0) {
    d.set_viewport({l.left_width, 0, l.right_width, l.height});
    const FaceView v = face_view(st.framing, static_cast<double>(l.right_width) / l.height);
    if (Status s = st.face->draw(d, {}, v.model, v.view, v.projection); !s) return s;
  }
  d.set_viewport({});
  return Ok{};
}

Status validate_frame(const TrackPreview::State& st, const TrackPreviewFrame& f) {
  if (f.image == nullptr) return Error(ErrorKind::kInvalid, kShowSource, "frame.image", "expected an image, found none (null)");
  if (f.image->empty() || f.image->dims != 2) {
    return Error(ErrorKind::kInvalid, kShowSource, "frame.image", "expected a non-empty 2D image, found an empty one");
  }
  if (f.image->type() != CV_8UC3) {
    return Error(ErrorKind::kInvalid, kShowSource, "frame.image",
                 "expected an 8-bit BGR image (CV_8UC3), found OpenCV type " + std::to_string(f.image->type()) + " with " +
                     std::to_string(f.image->channels()) + " channels");
  }
  if (f.found) {
    if (Status s = check_rows(f.landmarks, st.vertex_count, "frame.landmarks"); !s) return s;
  }
  return Ok{};  // the face: FaceAttachment::set_local_face checks it
}

Status check_template(const face::FaceTemplate& t) {
  const Eigen::Index n = t.neutral.rows();
  if (n < 1) return Error(ErrorKind::kInvalid, kOpenSource, "template.neutral", "expected at least 1 vertex, found 0");
  if (!t.neutral.allFinite()) return Error(ErrorKind::kInvalid, kOpenSource, "template.neutral", "expected finite numbers");
  if (t.triangles.rows() < 1) return Error(ErrorKind::kInvalid, kOpenSource, "template.triangles", "expected at least 1 triangle, found 0");
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      if (t.triangles(f, c) < 0 || t.triangles(f, c) >= n) {
        return Error(ErrorKind::kInvalid, kOpenSource, "template.triangles[" + std::to_string(f) + "]",
                     "expected vertex indices in [0, " + std::to_string(n) + "), found " + std::to_string(t.triangles(f, c)));
      }
    }
  }
  const std::vector<int>& ib = t.manifest.ibug68;
  for (std::size_t k = 0; k < ib.size(); ++k) {
    if (ib[k] < 0 || ib[k] >= n) {
      return Error(ErrorKind::kInvalid, kOpenSource, "template.manifest.ibug68[" + std::to_string(k) + "]",
                   "expected a vertex index in [0, " + std::to_string(n) + "), found " + std::to_string(ib[k]));
    }
  }
  return Ok{};
}

}  // namespace

TrackPreview::TrackPreview(std::unique_ptr<State> state) : state_(std::move(state)) {}
TrackPreview::~TrackPreview() = default;
TrackPreview::TrackPreview(TrackPreview&&) noexcept = default;
TrackPreview& TrackPreview::operator=(TrackPreview&&) noexcept = default;

Result<TrackPreview> TrackPreview::open(const face::FaceTemplate& t, const TrackPreviewOptions& o) {
  if (o.width < 2 || o.width > render::kMaxFramebufferSide || o.height < 1 || o.height > render::kMaxFramebufferSide) {
    return Error(ErrorKind::kInvalid, kOpenSource, "options.width, options.height",
                 "expected a width in [2, " + std::to_string(render::kMaxFramebufferSide) + "] and a height in [1, " +
                     std::to_string(render::kMaxFramebufferSide) + "], found " + std::to_string(o.width) + " x " + std::to_string(o.height));
  }
  if (Status s = check_template(t); !s) return s.error();
  auto made = render::Device::create({.backend = o.offscreen ? render::Backend::kEglSurfaceless : render::Backend::kGlfwWindow,
                                      .width = o.width,
                                      .height = o.height,
                                      .window_title = o.title,
                                      // show() must not wait for the display: the tracker's loop sets the pace.
                                      .vsync = false});
  if (!made) return made.error();
  auto st = std::make_unique<State>(std::move(made.value()));
  render::Device& d = st->device;
  st->window = !o.offscreen;
  st->vertex_count = t.neutral.rows();
  st->ibug68 = t.manifest.ibug68;
  st->framing = framing_of(t.neutral);
  // Lit as render's Lambert program (one-sided): the fixed camera sees the face from the front.
  auto attachment =
      avatar::FaceAttachment::create(std::make_shared<const face::FaceTemplate>(t), {.fit_to_head = false, .lit = o.lit, .two_sided = false});
  if (!attachment) return attachment.error();
  st->face.emplace(std::move(attachment).value());

  auto frame_texture = d.create_texture(cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0)));
  if (!frame_texture) return frame_texture.error();
  st->frame_texture = *frame_texture;
  auto status_texture = d.create_texture(cv::Mat(1, 1, CV_8UC4, cv::Scalar(0, 0, 0, 0)), {.filter = render::TextureFilter::kNearest});
  if (!status_texture) return status_texture.error();
  st->status_texture = *status_texture;

  auto quad = d.create_mesh(render::unit_quad());
  if (!quad) return quad.error();
  st->quad = *quad;
  auto points = d.create_mesh(points_mesh(st->vertex_count));
  if (!points) return points.error();
  st->points = *points;
  st->point_positions = render::VertexPositions::Zero(st->vertex_count, 3);
  if (!st->ibug68.empty()) {
    const auto n68 = static_cast<Eigen::Index>(st->ibug68.size());
    auto points68 = d.create_mesh(points_mesh(n68));
    if (!points68) return points68.error();
    st->points68 = *points68;
    st->point68_positions = render::VertexPositions::Zero(n68, 3);
  }
  if (Status s = draw_scene(*st); !s) return s.error();
  return TrackPreview(std::move(st));
}

Result<bool> TrackPreview::show(const TrackPreviewFrame& frame) {
  if (!state_) return Error(ErrorKind::kInvalid, kShowSource, "", "called on a moved-from TrackPreview");
  State& st = *state_;
  render::Device& d = st.device;
  if (st.window && !st.closed) {
    d.poll_events();
    // key_pressed: a key pressed and released between two show() calls still reads as pressed once.
    if (d.should_close() || d.key_pressed(render::Key::kEscape) || d.key_pressed(render::Key::kQ)) st.closed = true;
  }
  if (st.closed) return false;
  // Everything is checked before anything changes (the face by the attachment, which keeps its
  // previous face when it refuses one).
  if (Status s = validate_frame(st, frame); !s) return s.error();
  if (frame.face != nullptr) {
    if (Status s = st.face->set_local_face(*frame.face, *frame.image); !s) {
      return Error(s.error().kind(), kShowSource, "frame." + s.error().field(), s.error().what());
    }
  } else {
    st.face->hide();
  }

  if (Status s = d.update_texture(st.frame_texture, *frame.image); !s) return s.error();
  st.image_width = frame.image->cols;
  st.image_height = frame.image->rows;
  st.has_landmarks = false;
  if (frame.found) {
    st.point_positions.leftCols<2>() = frame.landmarks.cast<float>();
    st.point_positions.col(2).setZero();
    if (Status s = d.update_positions(st.points, st.point_positions); !s) return s.error();
    if (st.points68.valid()) {
      for (std::size_t k = 0; k < st.ibug68.size(); ++k) {
        st.point68_positions.row(static_cast<Eigen::Index>(k)) = st.point_positions.row(st.ibug68[k]);
      }
      if (Status s = d.update_positions(st.points68, st.point68_positions); !s) return s.error();
    }
    st.has_landmarks = true;
  }
  const render::Size fb = d.framebuffer_size();
  if (Status s = update_status(st, std::max(fb.width / 2, 1), frame.found, frame.status); !s) return s.error();
  st.shown = true;

  if (Status s = draw_scene(st); !s) return s.error();
  if (st.window) {
    if (Status s = d.swap_buffers(); !s) return s.error();
  }
  return true;
}

Result<cv::Mat> TrackPreview::read_pixels() const {
  if (!state_) return Error(ErrorKind::kInvalid, kReadSource, "", "called on a moved-from TrackPreview");
  State& st = *state_;
  if (st.window) {
    if (Status s = draw_scene(st); !s) return s.error();
  }
  return st.device.read_pixels(render::PixelFormat::kBgr);
}

}  // namespace avateer::apps
