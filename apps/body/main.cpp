// avateer-body: the body capturer. A 17-joint skeleton per frame (avatar_runtime/skeleton.h) from
// a BVH clip, a Kinect v1 recording, a replay of one of our recordings, a live OpenNI2/NiTE2
// sensor, or a generated walk (--synthetic: 10 s, endless with --loop), published as SkeletonFrames on avateer.<room>.<user>.body in real time.
//   avateer-body (--bvh FILE [--units m|cm|mm|inch|cmu] [--joint-map FILE] [--turn DEG]
//                 | --kinect FILE --kinect-format msrc12|utkinect|msr3d [--fps N]
//                 | --replay FILE [--replay-user U] | --openni | --synthetic)
//                --user U --room R [--nats URL | --offline] [--record FILE]
//                [--mirror] [--loop] [--max-frames N] [--quiet]
// Without --nats it joins the machine's shared private nats-server (net/shared_server.h),
// starting it if none runs; it announces itself (net/presence.h) while it publishes. Each frame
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
#include "avateer/avatar_runtime/openni.h"
#include "avateer/avatar_runtime/skeleton.h"
#include "avateer/data_schema/recording.h"
#include "avateer/net/channel.h"
#include "avateer/net/client.h"
#include "avateer/net/presence.h"
#include "avateer/net/shared_server.h"
#include "avateer/net/stream_stats.h"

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

struct Inputs {
  std::string bvh, units, joint_map, kinect, kinect_format, replay, replay_user;
  double turn = 0, fps = 0;
  bool openni = false, synthetic = false, loop = false;
};

Result<std::unique_ptr<avatar::BodySource>> open_source(const Inputs& in) {
  const avatar::SourceOptions so{.loop = in.loop};
  if (!in.bvh.empty()) {
    avatar::BvhSkeletonOptions o;
    o.turn_degrees = in.turn;
    if (!in.units.empty()) {
      auto u = avatar::parse_units(in.units);
      if (!u) return u.error();
      o.metres_per_unit = *u;
    }
    if (!in.joint_map.empty()) {
      auto m = avatar::read_joint_map(in.joint_map);
      if (!m) return m.error();
      o.joint_map = *m;
    }
    auto s = avatar::open_bvh_source(in.bvh, o, so);
    if (!s && !in.joint_map.empty()) return s.error().with_source(in.joint_map + " (for " + in.bvh + ")");
    return s;
  }
  if (!in.kinect.empty()) {
    if (in.kinect_format.empty())
      return Error(ErrorKind::kInvalid, "avateer-body", "--kinect-format", "needed with --kinect: msrc12, utkinect or msr3d");
    auto f = avatar::parse_kinect_format(in.kinect_format);
    if (!f) return f.error();
    return avatar::open_kinect_source(in.kinect, *f, {.fps = in.fps}, so);
  }
  if (!in.replay.empty()) return avatar::open_replay_source(in.replay, {.user = in.replay_user, .loop = in.loop});
  if (in.synthetic) return avatar::synthetic_walk_source({.loop = in.loop});
  return avatar::open_openni_source({});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-body: the body capturer: a 17-joint skeleton per frame on the user's body channel"};
  Inputs in;
  std::string user, room, nats_url, record;
  bool offline = false, mirror = false, quiet = false;
  long long max_frames = 0;
  auto* inputs = app.add_option_group("input", "exactly one body source");
  inputs->add_option("--bvh", in.bvh, "A BVH clip (joint names matched, units guessed unless --units)");
  inputs->add_option("--kinect", in.kinect, "A Kinect v1 skeleton recording (with --kinect-format)");
  inputs->add_option("--replay", in.replay, "An avateer recording (avateer-net record, avateer-body --record): its body frames");
  inputs->add_flag("--openni", in.openni, "A live depth sensor through OpenNI2 + NiTE2 (loaded at run time)");
  inputs->add_flag("--synthetic", in.synthetic, "A generated walk, for machines without any capture or clip (10 s; endless with --loop)");
  inputs->require_option(1);
  app.add_option("--units", in.units, "With --bvh: the file's unit (m, cm, mm, inch, cmu); default: guessed from the skeleton's height");
  app.add_option("--joint-map", in.joint_map, "With --bvh: a JSON file naming the BVH joint of each of the 17 ({\"torso\": \"Hips\", ...})");
  app.add_option("--turn", in.turn, "With --bvh: turn the clip about +Y by this many degrees (180: a +Z-facing character faces the sensor)");
  app.add_option("--kinect-format", in.kinect_format, "With --kinect: msrc12, utkinect or msr3d");
  app.add_option("--fps", in.fps, "With --kinect utkinect / msr3d: the frame rate the frame numbers count (default 30 / 15)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--replay-user", in.replay_user, "With --replay: whose body (needed when the recording holds several users')");
  app.add_option("--user", user, "Your user name (the channel avateer.<room>.<user>.body)");
  app.add_option("--room", room, "The room");
  app.add_option("--nats", nats_url, "A NATS server URL; default: the machine's shared private nats-server (started if none runs)");
  app.add_flag("--offline", offline, "Publish nothing; run as fast as possible, one line per frame (still writes --record)");
  app.add_option("--record", record, "Write the announce and every SkeletonFrame to this recording (net format)");
  app.add_flag("--mirror", mirror, "Swap left and right (mirror_skeleton: x negated, sides exchanged)");
  app.add_flag("--loop", in.loop, "Start the clip again at its end (file sources; --synthetic: walk on without end), times rising on");
  app.add_option("--max-frames", max_frames, "Stop after this many frames (0: the whole source)")->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", quiet, "Only the summary (and the guessed units)");
  CLI11_PARSE(app, argc, argv);

  if (!offline && (user.empty() || room.empty()))
    return fail(Error(ErrorKind::kInvalid, "avateer-body", "--user/--room", "both are needed to publish (or --offline)"));
  if (user.empty()) user = "me";
  if (room.empty()) room = "local";
  auto subject = net::channel_subject(room, user, net::Stream::kBody);
  if (!subject) return fail(subject.error());
  if (in.bvh.empty() && (!in.units.empty() || !in.joint_map.empty() || in.turn != 0)) {
    return fail(Error(ErrorKind::kInvalid, "avateer-body", "--units/--joint-map/--turn", "only with --bvh"));
  }

  auto source = open_source(in);
  if (!source) return fail(source.error());
  avatar::BodySource& body = **source;
  std::cerr << "avateer-body: " << body.description() << "\n";
  if (!quiet) std::cerr << "avateer-body: joints:\n" << avatar::describe(body.joint_map());

  // The network: --nats, the shared private server, or nothing.
  std::optional<net::SharedServer> shared;
  std::optional<net::Client> client;
  std::optional<net::Announcer> announcer;
  schema::ChannelAnnounce announce;
  announce.user = user;
  announce.room = room;
  announce.streams = {schema::StreamKind::kBody};
  announce.wall_clock_offset_ns = net::wall_clock_offset_ns();
  if (!offline) {
    std::string url = nats_url;
    if (url.empty()) {
      auto s = net::SharedServer::join();
      if (!s) return fail(s.error());
      url = s->url();
      shared.emplace(std::move(s).value());
    }
    auto c = net::Client::connect(url, {.name = "avateer-body"});
    if (!c) return fail(c.error());
    client.emplace(std::move(c).value());
    auto a = net::Announcer::start(*client, announce);
    if (!a) return fail(a.error());
    announcer.emplace(std::move(a).value());
    if (!quiet) std::cerr << "avateer-body: publishing on " << *subject << " via " << client->connected_url() << "\n";
  }
  const std::int64_t start_ns = net::monotonic_ns();
  const auto start = std::chrono::steady_clock::now();
  std::optional<schema::RecordingWriter> recording;
  if (!record.empty()) {
    auto pattern = net::user_pattern(room, user);
    if (!pattern) return fail(pattern.error());
    auto w = schema::RecordingWriter::create(record, {{*pattern}, start_ns + net::wall_clock_offset_ns()});
    if (!w) return fail(w.error());
    recording.emplace(std::move(w).value());
    auto announce_subject = net::channel_subject(room, user, net::Stream::kAnnounce);
    auto bytes = schema::encode_channel_announce(announce);
    if (!announce_subject || !bytes) return fail(!announce_subject ? announce_subject.error() : bytes.error());
    if (Status s = recording->append(*announce_subject, 0, *bytes); !s) return fail(s.error());
  }
  install_stop_signals();

  std::optional<Error> source_error, run_error;
  long long frames = 0, publish_failed = 0;
  std::uint64_t bytes_sent = 0;
  while (!stop_requested().load() && (max_frames <= 0 || frames < max_frames)) {
    auto next = body.next();
    if (!next) {
      source_error = next.error();
      break;
    }
    if (!*next) break;
    schema::SkeletonFrame f = std::move(**next);
    // The clip's time; paced to it unless offline or live (a sensor paces itself).
    std::int64_t clip_ns = f.capture_time_ns;
    if (body.live()) {
      clip_ns = net::monotonic_ns() - start_ns;
    } else if (!offline) {
      std::this_thread::sleep_until(start + std::chrono::nanoseconds(clip_ns));
      if (stop_requested().load()) break;
    }
    if (mirror) f = avatar::mirror_skeleton(f);
    f.user = user;
    f.sequence = static_cast<std::uint64_t>(frames);
    f.capture_time_ns = start_ns + clip_ns;  // this machine's monotonic clock
    auto bytes = schema::encode_skeleton_frame(f);
    if (!bytes) {
      run_error = bytes.error().with_source(body.description() + ", frame " + std::to_string(frames));
      break;
    }
    if (recording) {
      const std::int64_t offset = offline ? clip_ns : std::max<std::int64_t>(0, net::monotonic_ns() - start_ns);
      if (Status s = recording->append(*subject, offset, *bytes); !s) {
        run_error = s.error();
        break;
      }
    }
    if (client) {
      if (!client->publish(*subject, *bytes)) ++publish_failed;
      bytes_sent += bytes->size();
    }
    if (offline && !quiet) print_frame(f, clip_ns);
    ++frames;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (client) (void)client->flush(std::chrono::milliseconds(2000));
  if (recording) {
    if (Status s = recording->finish(); !s && !run_error) run_error = s.error();
  }
  std::printf("frames %lld  seconds %.2f  fps %.1f  source fps %.1f", frames, seconds, seconds > 0 ? static_cast<double>(frames) / seconds : 0.0,
              body.fps());
  if (client)
    std::printf("  published %llu bytes on %s, %lld refused", static_cast<unsigned long long>(bytes_sent), subject->c_str(), publish_failed);
  if (!record.empty() && !run_error) std::printf("  recorded to %s", record.c_str());
  std::printf("\n");
  std::fflush(stdout);
  if (run_error) {
    std::cerr << "avateer-body: " << run_error->message() << "\n";
    return 2;
  }
  if (source_error) {
    std::cerr << "avateer-body: the source ended with an error after " << frames << " frames: " << source_error->message() << "\n";
    return 2;
  }
  return 0;
}
