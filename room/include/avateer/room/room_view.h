// avateer/room/room_view.h — the room renderer: every user of a room (or the chosen users) on one
// AvatarScene (avatar-runtime scene.h), kept up to date from the room's channels.
//
// start() subscribes to the room's body, face and texture channels and follows its announces
// (net/presence.h). The newest frame of each user and stream waits in a latest-wins mailbox
// (net's LatestWins, filled on libnats's threads); step(now), called by the render loop at its own
// pace, then:
//   1. removes the users that left (presence's on_leave);
//   2. for each announced user, and each user a frame arrives from: adds an avatar the first time,
//      and again when its announce changes (avatar_id, template_id or an asset's id or digest);
//   3. gives each user its newest body, face and texture frame;
//   4. removes a user with no message and no announce for user_timeout_s seconds;
//   5. every half second, puts net's channel statistics on the HUD (latency only where the capture
//      times are on a clock related to this machine's, i.e. within 0..60 s);
//   6. updates the scene (AvatarScene::update(now)).
// The avatar of a user: the announce's asset of kind "avatar" (its id is also avatar_id), fetched
// into the asset cache (reused when a file of the announced size is there), with the announce's
// "bone-map" asset, else the bone map folder's <avatar stem>.json; else default_avatar (empty or
// "capsule": the capsule man) with default_bone_map; the capsule man when a file does not load.
// Its face template: template_override when set; else the announce's "template" and
// "template-manifest" assets when its template_id is not the default's; else the default template.
// Asset ids become file names: an id with a '/' or "." / ".." is refused, naming the user.
// What happens (joined, updated, removed, an asset that cannot be fetched) is told, one line at a
// time, to on_message; a warning about a stream is told once per user and stream.
//
//   auto view = RoomView::start(client, {.room = "lab"});
//   while (running) { view->step(seconds()); view->scene().draw(device, camera); }
//
// Failure: start() fails as the subscriptions and PresenceTracker::start do (kInvalid: a bad room
// or user name; kIo: the connection). step() does not fail: what goes wrong goes to on_message.
// Thread safety: step() and scene() from one thread; the mailboxes are filled on libnats's threads.
// Tests: tests/room/room_view_test.cpp.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avateer/avatar_runtime/scene.h"
#include "avateer/blendshapes/face_template.h"
#include "avateer/data_schema/result.h"

namespace avateer::net {
class Client;
}

namespace avateer::room {

struct RoomViewOptions {
  std::string room;
  std::vector<std::string> users;                               // empty: everyone in the room
  double user_timeout_s = 5.0;                                  // no message and no announce
  std::filesystem::path asset_cache;                            // empty: <temp>/avateer-view-assets
  std::shared_ptr<const face::FaceTemplate> template_override;  // every user's face template
  std::filesystem::path default_avatar;                         // empty or "capsule": the capsule man
  std::optional<std::filesystem::path> default_bone_map;
  std::filesystem::path bone_map_folder;  // <stem>.json for announced avatars without a bone map
  avatar::SceneOptions scene;
  std::function<void(const std::string&)> on_message;  // may be empty
};

class RoomView {
 public:
  // `client` must outlive the view.
  static Result<RoomView> start(net::Client& client, const RoomViewOptions& options);

  void step(double now_seconds);
  avatar::AvatarScene& scene();
  const avatar::AvatarScene& scene() const;

  RoomView(RoomView&&) noexcept;
  RoomView& operator=(RoomView&&) noexcept;
  ~RoomView();

 private:
  struct Impl;
  explicit RoomView(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avateer::room
