// avateer/avatar_runtime/face_attachment.h — a user's live face on their avatar: the FaceFrame's
// landmarks rebuilt into a 3D face by the paper's Algorithm 2 (blendshapes/reconstruct_face.h),
// textured with the user's TextureFrame, and placed at the avatar's chin anchor.
//
// The face mesh: N vertices (N = the template's vertex count; vertex i is landmark i), the
// template's triangles, one texture coordinate per vertex. Each FaceFrame with a face gives new
// vertices (Algorithm 2's output, template space and units, anchored at the template's chin-anchor
// vertex); a FaceFrame without a face (0 landmarks: the capturer lost it) hides the face until the
// next one that has a face.
//
// Placement (face_placement()), template space -> avatar world space (metres):
//   p_world = C * R * s * (p - a)
//     a  the template neutral's chin-anchor vertex (manifest.chin_anchor), where Algorithm 2 puts
//        the rebuilt face's chin anchor (its step 5 default);
//     s  the scale rule: s = face_height_fraction * head_height / face_height, with
//          face_height  the neutral's extent along y (template units; 0.19 for the default template,
//                       forehead top to chin), and
//          head_height  the avatar's height above its chin in the bind pose, bind_bounds.max().y()
//                       minus the bind chin anchor's y (metres; a human head is about 0.22 m chin to
//                       crown, its face from forehead top to chin about 0.19 m: hence the default
//                       fraction kFaceHeightFraction = 0.85).
//        When head_height is not positive (an avatar whose chin anchor is at its top), s is the
//        template's units in metres (units "m" 1, "cm" 0.01, "mm" 0.001, otherwise 1).
//     R  the head's rotation away from its bind pose: the rotation part of AvatarPose::chin_anchor
//        times the inverse of that of Avatar::chin_anchor_bind (each the nearest rotation to the
//        matrix, so a scaled bone does not scale the face). In the bind pose R = I, so the
//        template's axes are the avatar's (both +Y up, facing +Z: DESIGN.md): the face looks
//        where the avatar looks and turns with its head.
//     C  a translation to the chin anchor's position (AvatarPose::chin_anchor's last column), plus
//        (forward_offset + clearance) metres along the head's forward direction (R * +Z).
//   The clearance (head_clearance(), when fit_to_head): a chin anchor usually sits on the front
//   of the avatar's own face, and the template's face surface lies about as far forward as its
//   chin, so the avatar's head would hide most of it. The clearance moves the face forward until
//   its central part (the middle 60% of its width, the neutral placed at the bind pose) is in
//   front of the head's own surface: every bind-pose vertex of the head (vertices whose largest
//   weight is on the head node or a node below it, and rigid parts below it) over that part lies
//   behind the face vertex nearest to it in x-y (within 5% of the face's height) by 2% of the
//   face's height. 0 when the face is in front already, or the head has no such vertices.
//   Computed once per avatar (FaceAttachment::clearance()).
//
// Texture: a TextureFrame's JPEG (decoded with OpenCV) is an image of the frame whose FaceFrame
// has sequence face_sequence, and its texture coordinates are Algorithm 2's of THAT frame's
// landmarks (the JPEG may be shrunk: coordinates are normalised, so only the aspect must agree).
// The attachment remembers the texture coordinates of the last texcoord_history FaceFrames by
// sequence; a texture whose face frame has not arrived yet waits for it, and is used with the
// newest frame's coordinates once a frame two sequences later arrives without it. Until the first
// texture the face is drawn in untextured_color. Render uvs have v down (mesh.h): the face is drawn
// with (u, 1 - v) of Algorithm 2's (u, v up).
//
// The local case (set_local_face): a capturer showing its own face, Algorithm 2 already run on the
// frame it has in hand, gives the face and that frame together; no FaceFrame, JPEG or pairing.
//
// GPU side: one mesh (positions, normals and texture coordinates, each updated in place:
// render::Device::update_uvs for the coordinates) and one texture per attachment, made on the
// first draw and updated in place after; drawn with the attachment's own program (render's
// Lambert light times the texture, two-sided or not, or unlit).
//
//   auto face = FaceAttachment::create(tmpl).value();
//   face.set_face(face_frame);                          // Algorithm 2 (errors name the frame)
//   face.set_texture(texture_frame);                    // JPEG decode
//   face.draw(device, face_placement(avatar, pose, *tmpl, {}, face.clearance(avatar)), user_model, view, projection);
//
//   face.set_local_face(rebuilt, frame_bgr);            // or: the capturer's own face and frame
//   face.draw(device, {}, model, view, projection);     // identity placement: template space
//
// Thread safety: one thread's. Failures: set_face returns reconstruct_face's kInvalid (source
// "FaceFrame <user> #<sequence>"); set_texture kParse when the JPEG does not decode (source
// "TextureFrame <user> #<face_sequence>"); draw the render module's errors. Nothing is printed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>

#include "avateer/avatar_runtime/avatar.h"
#include "avateer/blendshapes/face_template.h"
#include "avateer/blendshapes/reconstruct_face.h"
#include "avateer/data_schema/result.h"
#include "avateer/data_schema/wire.h"
#include "avateer/render/device.h"

namespace avateer::avatar {

// The face's height (forehead top to chin) as a fraction of the avatar's chin-to-crown height.
inline constexpr float kFaceHeightFraction = 0.85f;

struct FaceAttachmentOptions {
  float face_height_fraction = kFaceHeightFraction;             // > 0
  float forward_offset = 0.0f;                                  // metres along the head's forward (+Z at bind)
  bool fit_to_head = true;                                      // add head_clearance() (see the file comment)
  Eigen::Vector4f untextured_color{0.87f, 0.72f, 0.62f, 1.0f};  // RGBA before the first texture
  bool lit = true;                                              // render's Lambert light times the texture
  bool two_sided = true;              // lit: |n.l|, a face seen from behind lit like its front; false: max(n.l, 0), as render's kLambert
  std::size_t texcoord_history = 64;  // FaceFrames remembered for their textures
};

// The avatar's height above its chin in the bind pose (metres; see the file comment).
float avatar_head_height(const Avatar& avatar);
// The scale rule s (metres per template unit; see the file comment).
float face_scale(const Avatar& avatar, const face::FaceTemplate& t, const FaceAttachmentOptions& options = {});

struct FacePlacement {
  Eigen::Matrix4f template_to_avatar = Eigen::Matrix4f::Identity();  // C * R * s * T(-a)
  float scale = 1.0f;                                                // s
};

// The forward distance (metres, >= 0) that puts the face in front of the avatar's own head (see
// the file comment). Costs one pass over the avatar's vertices.
float head_clearance(const Avatar& avatar, const face::FaceTemplate& t, const FaceAttachmentOptions& options = {});

// The placement of the face for one pose of the avatar, `clearance` metres forward of the chin
// anchor besides options.forward_offset (FaceAttachment::clearance() caches head_clearance()).
// Requires t.manifest.chin_anchor (checked by FaceAttachment::create; without it the anchor vertex
// is taken as the origin).
FacePlacement face_placement(const Avatar& avatar, const AvatarPose& pose, const face::FaceTemplate& t, const FaceAttachmentOptions& options = {},
                             float clearance = 0.0f);

class FaceAttachment {
 public:
  // Fails (kInvalid, source "FaceAttachment") on a null or invalid template, a template without a
  // chin anchor or without triangles, or face_height_fraction <= 0.
  static Result<FaceAttachment> create(std::shared_ptr<const face::FaceTemplate> t, FaceAttachmentOptions options = {});

  ~FaceAttachment();
  FaceAttachment(FaceAttachment&&) noexcept;
  FaceAttachment& operator=(FaceAttachment&&) noexcept;
  FaceAttachment(const FaceAttachment&) = delete;
  FaceAttachment& operator=(const FaceAttachment&) = delete;

  // Algorithm 2 on the frame's landmarks (N x 2 pixels of an image_width x image_height frame).
  // A frame without landmarks hides the face (Ok). On an error the face keeps its previous state.
  Status set_face(const schema::FaceFrame& frame);
  // Decodes the JPEG and pairs it with its FaceFrame's texture coordinates (see the file comment).
  Status set_texture(const schema::TextureFrame& frame);
  // The local case: `face`, Algorithm 2's output for `image` (reconstruct_face on the image's
  // landmarks), textured with that image at the face's own coordinates, both in use at once (a
  // texture waiting for its FaceFrame is dropped). face: N rows of finite vertices and texcoords
  // (v up, as reconstruct_face gives them); image: BGR (CV_8UC3), non-empty, copied. Fails with
  // kInvalid (source "FaceAttachment::set_local_face", field "face.vertices", "face.texcoords[i]"
  // or "image"), changing nothing.
  Status set_local_face(const face::ReconstructedFace& face, const cv::Mat& image);
  // Hides the face (as a FaceFrame without landmarks does) until the next face is set.
  void hide();

  bool visible() const;                                  // a face to draw
  const face::ReconstructedFace* reconstructed() const;  // the last good face, or nullptr
  const cv::Mat& texture_image() const;                  // BGR of the texture in use; empty before one
  // The texture coordinates in use (N x 2, render convention: v down), or 0 rows before a face.
  const render::VertexUvs& texcoords() const;
  const face::FaceTemplate& face_template() const;
  const FaceAttachmentOptions& options() const;
  // head_clearance(avatar, template, options) when options.fit_to_head, else 0; remembered for the
  // last avatar asked about (by address).
  float clearance(const Avatar& avatar);

  // The face's vertices placed in avatar world space (N x 3, metres); 0 rows when not visible.
  render::VertexPositions placed_vertices(const FacePlacement& placement) const;

  // Draws the face (nothing when not visible): model = the user's placement in the scene (applied
  // after `placement`), view and projection as camera.h.
  Status draw(render::Device& device, const FacePlacement& placement, const Eigen::Matrix4f& model, const Eigen::Matrix4f& view,
              const Eigen::Matrix4f& projection);
  // Frees the mesh, texture and program made on `device` (no-op for another Device).
  void release(render::Device& device);

  struct State;

 private:
  explicit FaceAttachment(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace avateer::avatar
