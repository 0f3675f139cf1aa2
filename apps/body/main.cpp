// avateer-body: the body capturer. A 17-joint skeleton per frame (avatar_runtime/skeleton.h) from
// a BVH clip, a Kinect v1 recording, a replay of one of our recordings, a live OpenNI2/NiTE2
// sensor, or a generated walk (--synthetic: 10 s, endless with --loop), published as SkeletonFrames on avateer.<room>.<user>.body in real time.
//   avateer-body (--bvh FILE [--units m|cm|mm|inch|cmu] [--joint-map FILE] [--turn DEG]
//                 | --kinect FILE --kinect-format msrc12|utkinect|msr3d [--fps N]
//                 | --replay FILE [--replay-user U] | --openni | --synthetic)
//                --user U --room R [--nats URL | --offline] [--record FILE]
//                [--avatar FILE [--bone-map FILE]] [--mirror] [--loop] [--max-frames N] [--quiet]
// Without --nats it joins the machine's shared private nats-server (net/shared_server.h),
// starting it if none runs; it announces itself (net/presence.h) while it publishes, offering
// --avatar (and its --bone-map) as assets for renderers to show it with. Each frame
// goes out at its capture time (the clip's time since its first frame); --offline publishes
// nothing and runs as fast as it can, printing one line per frame (unless --quiet), and still
// writes --record. Exit status: 0 at the end of the source (or --max-frames, or SIGINT/SIGTERM),
// 1 on bad input or a failure to start, 2 when the source or the output broke mid-run.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "../common/cli.h"
#include "avateer/avatar_runtime/body_source.h"
#include "avateer/avatar_runtime/skeleton.h"
#include "avateer/net/client.h"
#include "avateer/net/shared_server.h"
#include "avateer/net/stream_stats.h"
#include "avateer/room/body_publisher.h"

using namespace avateer;

namespace {

using avateer::apps::fail;
using avateer::apps::install_stop_signals;
using avateer::apps::stop_requested;

// One line per frame for --offline: time, then the torso, head and wrists (metres).
void print_frame(const schema::SkeletonFrame& f, std::int64_t clip_ns) {
  const auto& j = f.joints;
  auto p = [&](schema::SkeletonJoint k) { return j[static_cast<int>(k)].position; };
  const Eigen::Vector3f t = p(schema::SkeletonJoint::kTorso), h = p(schema::SkeletonJoint::kHead);
  const Eigen::Vector3f lw = p(schema::SkeletonJoint::kLeftWrist), rw = p(schema::SkeletonJoint::kRightWrist);
  std::printf("frame %llu  t %.3f s  torso %+.3f %+.3f %+.3f  head %+.3f %+.3f %+.3f  l_wrist %+.3f %+.3f %+.3f  r_wrist %+.3f %+.3f %+.3f\n",
              static_cast<unsigned long long>(f.sequence), static_cast<double>(clip_ns) * 1e-9, t.x(), t.y(), t.z(), h.x(), h.y(), h.z(), lw.x(),
              lw.y(), lw.z(), rw.x(), rw.y(), rw.z());
}

struct Args {
  avatar::BodySourceSpec source;
  std::string bvh, kinect, replay, avatar, bone_map;
  bool openni = false, synthetic = false;
  room::BodyPublisherOptions publish;
  std::string nats_url, record;
  bool offline = false, mirror = false, quiet = false;
  long long max_frames = 0;
};

void add_options(CLI::App& app, Args& a) {
  auto* inputs = app.add_option_group("input", "exactly one body source");
  inputs->add_option("--bvh", a.bvh, "A BVH clip (joint names matched, units guessed unless --units)");
  inputs->add_option("--kinect", a.kinect, "A Kinect v1 skeleton recording (with --kinect-format)");
  inputs->add_option("--replay", a.replay, "An avateer recording (avateer-net record, avateer-body --record): its body frames");
  inputs->add_flag("--openni", a.openni, "A live depth sensor through OpenNI2 + NiTE2 (loaded at run time)");
  inputs->add_flag("--synthetic", a.synthetic, "A generated walk, for machines without any capture or clip (10 s; endless with --loop)");
  inputs->require_option(1);
  avatar::BodySourceSpec& s = a.source;
  app.add_option("--units", s.units, "With --bvh: the file's unit (m, cm, mm, inch, cmu); default: guessed from the skeleton's height");
  app.add_option("--joint-map", s.joint_map, "With --bvh: a JSON file naming the BVH joint of each of the 17 ({\"torso\": \"Hips\", ...})");
  app.add_option("--turn", s.turn_degrees, "With --bvh: turn the clip about +Y by this many degrees (180: a +Z-facing character faces the sensor)");
  app.add_option("--kinect-format", s.kinect_format, "With --kinect: msrc12, utkinect or msr3d");
  app.add_option("--fps", s.fps, "With --kinect utkinect / msr3d: the frame rate the frame numbers count (default 30 / 15)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--replay-user", s.user, "With --replay: whose body (needed when the recording holds several users')");
  app.add_option("--user", a.publish.user, "Your user name (the channel avateer.<room>.<user>.body)");
  app.add_option("--room", a.publish.room, "The room");
  app.add_option("--avatar", a.avatar, "An avatar (glTF / GLB / VRM) offered in the announce for renderers to show you with");
  app.add_option("--bone-map", a.bone_map, "With --avatar: its bone-map JSON, offered too");
  app.add_option("--nats", a.nats_url, "A NATS server URL; default: the machine's shared private nats-server (started if none runs)");
  app.add_flag("--offline", a.offline, "Publish nothing; run as fast as possible, one line per frame (still writes --record)");
  app.add_option("--record", a.record, "Write the announce and every SkeletonFrame to this recording (net format)");
  app.add_flag("--mirror", a.mirror, "Swap left and right (mirror_skeleton: x negated, sides exchanged)");
  app.add_flag("--loop", s.loop, "Start the clip again at its end (file sources; --synthetic: walk on without end), times rising on");
  app.add_option("--max-frames", a.max_frames, "Stop after this many frames (0: the whole source)")->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", a.quiet, "Only the summary (and the guessed units)");
}

// The options into the source spec and the publisher's options.
Status finish_args(Args& a) {
  using Kind = avatar::BodySourceSpec::Kind;
  avatar::BodySourceSpec& s = a.source;
  if (!a.bvh.empty()) s.kind = Kind::kBvh, s.path = a.bvh;
  if (!a.kinect.empty()) s.kind = Kind::kKinect, s.path = a.kinect;
  if (!a.replay.empty()) s.kind = Kind::kReplay, s.path = a.replay;
  if (a.openni) s.kind = Kind::kOpenNi;
  if (a.synthetic) s.kind = Kind::kSynthetic;
  room::BodyPublisherOptions& p = a.publish;
  if (!a.offline && (p.user.empty() || p.room.empty()))
    return Error(ErrorKind::kInvalid, "avateer-body", "--user/--room", "both are needed to publish (or --offline)");
  if (p.user.empty()) p.user = "me";
  if (p.room.empty()) p.room = "local";
  if (!a.avatar.empty()) p.avatar = a.avatar;
  if (!a.bone_map.empty()) p.bone_map = a.bone_map;
  if (!a.record.empty()) p.record = a.record;
  return Ok{};
}

// A spec error in the words of the command line: the option, not the spec's field.
Error in_option_words(const Error& e) {
  static constexpr std::pair<const char*, const char*> kFlags[] = {
      {"units", "--units"}, {"joint_map", "--joint-map"}, {"turn_degrees", "--turn"}, {"kinect_format", "--kinect-format"},
      {"fps", "--fps"},     {"user", "--replay-user"},    {"loop", "--loop"}};
  if (e.source() != "body source spec") return e;
  for (const auto& [field, flag] : kFlags) {
    if (e.field() == field) return Error(e.kind(), "avateer-body", flag, e.what());
  }
  return e.with_source("avateer-body");
}

// The frames of `body` through `pub`, paced to their times unless offline or live.
struct RunResult {
  long long frames = 0;
  std::optional<Error> source_error, run_error;
};
RunResult run(avatar::BodySource& body, room::BodyPublisher& pub, const Args& a) {
  RunResult r;
  const auto start = std::chrono::steady_clock::now();
  while (!stop_requested().load() && (a.max_frames <= 0 || r.frames < a.max_frames)) {
    auto next = body.next();
    if (!next || !*next) {
      if (!next) r.source_error = next.error();
      break;
    }
    schema::SkeletonFrame f = std::move(**next);
    std::int64_t clip_ns = f.capture_time_ns;  // the clip's time; a sensor paces itself
    if (body.live()) {
      clip_ns = net::monotonic_ns() - pub.start_ns();
    } else if (!a.offline) {
      std::this_thread::sleep_until(start + std::chrono::nanoseconds(clip_ns));
      if (stop_requested().load()) break;
    }
    if (a.mirror) f = avatar::mirror_skeleton(f);
    if (Status s = pub.publish(f, clip_ns); !s) {
      r.run_error = s.error().with_source(body.description() + ", frame " + std::to_string(r.frames));
      break;
    }
    f.sequence = static_cast<std::uint64_t>(r.frames);
    if (a.offline && !a.quiet) print_frame(f, clip_ns);
    ++r.frames;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-body: the body capturer: a 17-joint skeleton per frame on the user's body channel"};
  Args a;
  add_options(app, a);
  CLI11_PARSE(app, argc, argv);
  if (Status s = finish_args(a); !s) return fail(s.error());
  auto source = avatar::open_body_source(a.source);
  if (!source) return fail(in_option_words(source.error()));
  avatar::BodySource& body = **source;
  std::cerr << "avateer-body: " << body.description() << "\n";
  if (!a.quiet) std::cerr << "avateer-body: joints:\n" << avatar::describe(body.joint_map());

  // The network: --nats, the shared private server, or nothing.
  std::optional<net::SharedServer> shared;
  std::optional<net::Client> client;
  if (!a.offline) {
    std::string url = a.nats_url;
    if (url.empty()) {
      auto s = net::SharedServer::join();
      if (!s) return fail(s.error());
      url = s->url();
      shared.emplace(std::move(s).value());
    }
    auto c = net::Client::connect(url, {.name = "avateer-body"});
    if (!c) return fail(c.error());
    client.emplace(std::move(c).value());
  }
  a.publish.live = body.live();
  auto pub = room::BodyPublisher::start(client ? &*client : nullptr, a.publish);
  if (!pub) return fail(pub.error());
  if (client && !a.quiet) std::cerr << "avateer-body: publishing on " << pub->subject() << " via " << client->connected_url() << "\n";
  install_stop_signals();
  const auto start = std::chrono::steady_clock::now();
  RunResult r = run(body, *pub, a);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto stats = pub->finish();
  if (!stats && !r.run_error) r.run_error = stats.error();
  std::printf("frames %lld  seconds %.2f  fps %.1f  source fps %.1f", r.frames, seconds, seconds > 0 ? static_cast<double>(r.frames) / seconds : 0.0,
              body.fps());
  if (client && stats)
    std::printf("  published %llu bytes on %s, %llu refused", static_cast<unsigned long long>(stats->bytes), pub->subject().c_str(),
                static_cast<unsigned long long>(stats->publish_failed));
  if (!a.record.empty() && !r.run_error) std::printf("  recorded to %s", a.record.c_str());
  std::printf("\n");
  std::fflush(stdout);
  if (r.run_error) {
    std::cerr << "avateer-body: " << r.run_error->message() << "\n";
    return 2;
  }
  if (r.source_error) {
    std::cerr << "avateer-body: the source ended with an error after " << r.frames << " frames: " << r.source_error->message() << "\n";
    return 2;
  }
  return 0;
}
