// avateer-track's local preview window: what the live face tracker sees and what it rebuilds.
//
// A TrackPreview is one window (GLFW, through render/device.h) or one offscreen EGL surfaceless
// framebuffer (tests, `--preview` without a display), split in two halves side by side:
//   left   the camera frame, letterboxed (aspect kept, centred, background bars), with the tracked
//          landmarks over it as square GL points: the 68 correspondence vertices (manifest.ibug68)
//          large and coloured (kCorrespondenceColor), every other landmark small (kLandmarkColor);
//          and a status bar along the top: a marker that is green when the face is found and red
//          when it is lost, then the caller's status text (fps, fit quality, ...).
//   right  the 3D face rebuilt by the paper's Algorithm 2 (blendshapes/reconstruct_face.h): the
//          template's triangles over the N reconstructed vertices, textured with the same frame at
//          the reconstruction's texture coordinates, lit (the render module's Lambert light,
//          one-sided as its kLambert program, times the texture) or unlit (the frame's colours as
//          they are), seen by a fixed frontal camera that frames the template's neutral
//          (frontal_face_view()). It is drawn by avatar-runtime's FaceAttachment (the renderer's
//          own face on an avatar; set_local_face: the face with the frame it was rebuilt from,
//          placed in template space).
// Each show() uploads the frame as a GL texture for the left half (render::unit_quad()) and hands
// it with the face to the FaceAttachment (which keeps its own copy and texture), updates the
// landmark meshes in place (their sizes are fixed at open()), draws, and for a window swaps buffers.
//
//   auto preview = TrackPreview::open(tmpl, {.offscreen = !has_display});
//   if (!preview) return preview.error();                     // e.g. no display, no EGL
//   for (;;) {
//     ... track `frame`, rebuild `face` = face::reconstruct_face(landmarks, W, H, tmpl) ...
//     Result<bool> open = preview->show({&frame, found, landmarks, found ? &*face : nullptr, status});
//     if (!open) return open.error();
//     if (!*open) break;                                       // window closed, Esc or Q
//   }
//
// Coordinates, window side: window pixels, x right, y DOWN, 0-based, pixel (c, r) covering the
// square [c, c + 1) x [r, r + 1) of "edge" coordinates, its centre at (c + 0.5, r + 0.5) in edge
// coordinates and at (c, r) in pixel-centre coordinates (the avateer image convention). The left
// half is columns [0, left_width), the right half [left_width, window width), left_width = floor(
// width / 2). Image side: the frame's pixels, x right, y down, 0-based pixel centres. The letterbox
// (track_preview_layout()) scales the image by
//   s = min(left_width / W, height / H)                           (window pixels per image pixel)
// and places its top-left corner (the top-left edge of pixel (0, 0)) at the edge coordinates
//   (image_x, image_y) = ((left_width - s W) / 2, (height - s H) / 2)   (not rounded)
// so that an image point (x, y) shows at the window pixel-centre coordinates
//   X = image_x + (x + 0.5) s - 0.5,    Y = image_y + (y + 0.5) s - 0.5
// i.e. in window pixel (round(X), round(Y)). A landmark point is a square of its point size
// centred there. Tests: tests/apps/track_preview_test.cpp.
//
// Texture coordinates: ReconstructedFace::texcoords are (u, v) with v UP (face_template.h); the
// render module's uvs have v down (mesh.h), so the face is drawn with (u, 1 - v). The frame's top
// row is at v = 1, that is at image y = 0, as reconstruct_face's step 1 defines it.
//
// Ownership: the TrackPreview owns its render::Device (and so the window) and every GPU resource;
// show() copies what it needs from the frame (into GPU memory, and the face's copy of the image) and
// keeps no pointer to it.
// Thread safety: none; use it on the thread that opened it (for a window, the main thread: GLFW).
// Failures: open() fails like render::Device::create (kUnsupported: no display, no EGL, no OpenGL
// 3.3) or with kInvalid on bad options or a template it cannot draw (as FaceAttachment::create:
// one without a chin anchor, which Algorithm 2 needs too). show() fails with kInvalid,
// drawing nothing and changing nothing, on a frame it cannot show (no image, an empty image, not
// CV_8UC3, found with landmarks that are not N x 2 or not finite, a face whose vertices or
// texcoords are not N rows of finite numbers). Nothing is printed. A moved-from TrackPreview
// returns kInvalid from every call.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>

#include "avateer/blendshapes/face_template.h"
#include "avateer/blendshapes/reconstruct_face.h"
#include "avateer/data_schema/result.h"

namespace avateer::apps {

// Drawing constants. Colours are RGBA in [0, 1].
inline constexpr std::array<float, 4> kTrackBackgroundColor = {0.12f, 0.13f, 0.15f, 1.0f};  // as avateer-template preview
inline constexpr std::array<float, 4> kLandmarkColor = {1.0f, 1.0f, 1.0f, 1.0f};            // white
inline constexpr std::array<float, 4> kCorrespondenceColor = {1.0f, 0.0f, 1.0f, 1.0f};      // magenta: no skin tone
inline constexpr float kLandmarkPointSize = 2.0f;        // pixels: a dense template's points must not hide the face
inline constexpr float kCorrespondencePointSize = 6.0f;  // pixels: the 68 stand out
// The status bar: the top kStatusBarHeight rows of the left half, a translucent dark band (the
// frame shows through) with, at columns and rows [kStatusMarkerOffset, kStatusMarkerOffset +
// kStatusMarkerSize), a square marker of kFoundColor or kLostColor, then the status text in white.
inline constexpr int kStatusBarHeight = 24;
inline constexpr int kStatusMarkerOffset = 6;
inline constexpr int kStatusMarkerSize = 12;
inline constexpr std::array<float, 4> kFoundColor = {0.2f, 0.85f, 0.3f, 1.0f};
inline constexpr std::array<float, 4> kLostColor = {0.9f, 0.2f, 0.2f, 1.0f};

// One frame to show. Every pointer is borrowed for the call only.
struct TrackPreviewFrame {
  const cv::Mat* image = nullptr;                 // the camera frame, BGR, CV_8UC3, any size the GL allows
  bool found = false;                             // a face is tracked in this frame
  Eigen::MatrixX2d landmarks;                     // N x 2 image pixels (x right, y down, 0-based) when found;
                                                  // ignored (may be empty) when not
  const face::ReconstructedFace* face = nullptr;  // Algorithm 2's face (N vertices); null: none drawn
  std::string status;                             // the status text after the marker (ASCII; others show as '?')
};

struct TrackPreviewOptions {
  int width = 1280, height = 480;  // the window's client area (or framebuffer), pixels; width >= 2, height >= 1
  bool offscreen = false;          // true: EGL surfaceless (tests, --preview without a display)
  std::string title = "avateer-track";
  bool lit = true;  // the face lit (Lambert times texture) or the frame's colours unlit
};

// Where things go in a window of width x height pixels showing an image of image_width x
// image_height pixels (see the header comment for the conventions).
struct TrackPreviewLayout {
  int left_width = 0;               // the left half: columns [0, left_width)
  int right_width = 0;              // the right half: columns [left_width, left_width + right_width)
  int height = 0;                   // both halves: rows [0, height)
  double image_x = 0, image_y = 0;  // edge coordinates of the image's top-left corner
  double image_scale = 0;           // window pixels per image pixel (s)

  // An image point (pixel-centre coordinates) -> window pixel-centre coordinates (X, Y).
  Eigen::Vector2d image_to_window(const Eigen::Vector2d& image_point) const;
};

// The letterbox above. A window narrower than 2 pixels or lower than 1, or an image side below 1,
// gives the all-zero layout (nothing can be shown: a minimised window's 0 x 0 framebuffer).
TrackPreviewLayout track_preview_layout(int width, int height, int image_width, int image_height);

// The right half's fixed camera, OpenGL conventions (render/camera.h): model recentres the template
// on its neutral's bounding-box centre, view looks at it from +Z with +Y up (the face's own left,
// +X, on the viewer's right), projection is a perspective whose vertical field of view (25 degrees,
// or less where the viewport is narrower than tall, so that the width fits too) holds the neutral's
// bounding sphere with 5% to spare. mvp = projection * view * model. `aspect` = viewport width /
// height; a value that is not > 0 counts as 1. The neutral must be non-empty and finite (open()
// checks it).
struct FaceView {
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
};
FaceView frontal_face_view(const face::FaceTemplate& t, double aspect);

class TrackPreview {
 public:
  // Opens the window (offscreen: the framebuffer) and makes the GPU resources for template `t`
  // (copied: the preview does not keep a reference). Fails (kInvalid) on a size out of range or a
  // template without vertices or triangles, or with out-of-range triangle or ibug68 indices; or as
  // render::Device::create does.
  static Result<TrackPreview> open(const face::FaceTemplate& t, const TrackPreviewOptions& options);

  ~TrackPreview();
  TrackPreview(TrackPreview&&) noexcept;
  TrackPreview& operator=(TrackPreview&&) noexcept;
  TrackPreview(const TrackPreview&) = delete;
  TrackPreview& operator=(const TrackPreview&) = delete;

  // Draws one frame (see the header comment). Window: handles pending events first, and returns
  // false, without drawing, once the user has closed the window or pressed Esc or Q (and on every
  // later call); otherwise draws and swaps. Offscreen: draws and returns true.
  Result<bool> show(const TrackPreviewFrame& frame);

  // The picture the last show() drew (the background before any), BGR CV_8UC3, framebuffer size,
  // row 0 at the TOP. For a window it draws that frame again from what is on the GPU (the back
  // buffer is undefined after a swap) and reads it without swapping.
  Result<cv::Mat> read_pixels() const;

  struct State;

 private:
  explicit TrackPreview(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace avateer::apps
