// avateer-net: the channels of a room, from the command line (net/).
//   avateer-net serve [--config FILE]        run Debian's nats-server with FILE (net/configs/), or
//                                            the shared local server of this machine (prints its URL)
//   avateer-net who --room R                 every live publisher in R (a `_who` request)
//   avateer-net stats --room R [--seconds N] per-channel rate, loss, skips and latency, every second
//   avateer-net record --room R --out FILE [--seconds N]   the room's channels to a recording
//   avateer-net replay FILE [--room R] [--speed X] [--loop]  publish a recording with its timing
//   avateer-net dump FILE                    a recording decoded, as JSON (net/recording_tools.h)
//   avateer-net merge IN... --out FILE       recordings joined into one, on their common clock
// Every command but `serve --config` takes --url URL; without it, it joins (or starts) the shared
// local nats-server of this machine (net/shared_server.h).
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <stop_token>
#include <thread>

#include "../common/cli.h"
#include "avateer/data_schema/recording.h"
#include "avateer/net/client.h"
#include "avateer/net/presence.h"
#include "avateer/net/recording.h"
#include "avateer/net/server.h"
#include "avateer/net/shared_server.h"
#include "avateer/net/stream_stats.h"
#include "recording_tools.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

using avateer::apps::fail;
using avateer::apps::install_stop_signals;
using avateer::apps::stop_requested;

// Sleeps until `seconds` pass (0: until a signal) or a signal arrives.
void wait_for(double seconds, const std::function<void()>& every_second = {}) {
  const auto start = std::chrono::steady_clock::now();
  auto next = start + std::chrono::seconds(1);
  while (!stop_requested().load()) {
    const auto now = std::chrono::steady_clock::now();
    if (seconds > 0 && now - start >= std::chrono::duration<double>(seconds)) break;
    if (now >= next) {
      if (every_second) every_second();
      next += std::chrono::seconds(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// A connection to --url, or to the shared local server (kept joined while `shared` lives).
struct Connection {
  std::optional<net::SharedServer> shared;
  std::optional<net::Client> client;
};

Result<Connection> connect(const std::string& url, const std::string& name) {
  Connection c;
  std::string target = url;
  if (target.empty()) {
    auto joined = net::SharedServer::join();
    if (!joined) return joined.error();
    target = joined->url();
    c.shared.emplace(std::move(*joined));
  }
  auto client = net::Client::connect(target, {.name = name});
  if (!client) return client.error();
  c.client.emplace(std::move(*client));
  return c;
}

int serve(const std::string& config) {
  if (config.empty()) {
    auto joined = net::SharedServer::join();
    if (!joined) return fail(joined.error());
    std::cout << joined->url() << (joined->started_it() ? "  (started)" : "  (already running)") << "\n" << std::flush;
    wait_for(0);
    return 0;
  }
  auto exe = net::find_nats_server();
  if (!exe) return fail(exe.error());
  // Check the file first (nats-server -t), so that a bad config gets a clear message.
  const std::string check = exe->string() + " -c '" + config + "' -t > /dev/null 2>&1";
  if (config.find('\'') != std::string::npos) return fail(Error(ErrorKind::kInvalid, config, "config", "a quote in the path"));
  if (std::system(check.c_str()) != 0) {
    return fail(Error(ErrorKind::kInvalid, config, "", "nats-server refuses this config (run nats-server -c FILE -t to see why)"));
  }
  std::cout << "nats-server -c " << config << "\n" << std::flush;
  ::execl(exe->c_str(), exe->c_str(), "-c", config.c_str(), static_cast<char*>(nullptr));
  return fail(Error(ErrorKind::kIo, exe->string(), "", "cannot run it"));
}

int who(const std::string& url, const std::string& room, double timeout) {
  auto c = connect(url, "avateer-net who");
  if (!c) return fail(c.error());
  auto r = net::who(*c->client, room, std::chrono::milliseconds(static_cast<int>(timeout * 1000)));
  if (!r) return fail(r.error());
  for (const schema::ChannelAnnounce& a : r->announces) {
    std::cout << a.user;
    for (schema::StreamKind s : a.streams) std::cout << " " << schema::to_string(s);
    if (!a.template_id.empty()) std::cout << "  template " << a.template_id;
    if (!a.avatar_id.empty()) std::cout << "  avatar " << a.avatar_id;
    std::cout << "  (" << a.assets.size() << " assets)\n";
  }
  std::cout << r->announces.size() << " in room " << room;
  if (r->malformed) std::cout << ", " << r->malformed << " malformed replies";
  std::cout << "\n";
  return 0;
}

void print_stats(const net::StreamStats& stats) {
  std::printf("%-24s %-8s %8s %8s %6s %6s %6s %8s %8s %8s\n", "user", "stream", "frames", "rate Hz", "lost", "reord", "skip", "p50 ms", "p99 ms",
              "max ms");
  for (const net::ChannelStatistics& s : stats.snapshot()) {
    std::printf("%-24s %-8s %8llu %8.1f %6llu %6llu %6llu %8.2f %8.2f %8.2f\n", s.channel.user.c_str(), net::to_string(s.channel.stream),
                static_cast<unsigned long long>(s.frames), s.rate_hz, static_cast<unsigned long long>(s.lost),
                static_cast<unsigned long long>(s.reordered), static_cast<unsigned long long>(s.skipped), s.latency.p50_ms, s.latency.p99_ms,
                s.latency.max_ms);
  }
  std::fflush(stdout);
}

int stats(const std::string& url, const std::string& room, double seconds) {
  auto c = connect(url, "avateer-net stats");
  if (!c) return fail(c.error());
  // Capture times are on each capturer's monotonic clock; its announce says how to make them
  // wall-clock times (for capturers on this machine the offsets agree).
  std::mutex mu;
  std::map<std::string, std::int64_t> offsets;
  net::SubscribeOptions o;
  o.channel_stats = std::make_shared<net::StreamStats>();
  o.capture_clock_offset = [&](const net::Channel& ch) {
    std::lock_guard<std::mutex> lock(mu);
    auto it = offsets.find(ch.user);
    return it == offsets.end() ? net::wall_clock_offset_ns() : it->second;
  };
  auto announces = c->client->subscribe_announce({room}, [&](const net::Channel& ch, schema::ChannelAnnounce a) {
    std::lock_guard<std::mutex> lock(mu);
    offsets[ch.user] = a.wall_clock_offset_ns;
  });
  if (!announces) return fail(announces.error());
  auto bodies = c->client->subscribe_body(
      {room}, [](const net::Channel&, schema::SkeletonFrame) {}, o);
  if (!bodies) return fail(bodies.error());
  auto faces = c->client->subscribe_face(
      {room}, [](const net::Channel&, schema::FaceFrame) {}, o);
  if (!faces) return fail(faces.error());
  const net::StreamStats& stats = *o.channel_stats;
  wait_for(seconds, [&] { print_stats(stats); });
  print_stats(stats);
  const auto sb = bodies->stats(), sf = faces->stats();
  std::printf("malformed %llu, dropped by the client %llu\n", static_cast<unsigned long long>(sb.malformed + sf.malformed),
              static_cast<unsigned long long>(sb.dropped + sf.dropped));
  return 0;
}

int record(const std::string& url, const std::string& room, const std::string& out, double seconds) {
  auto c = connect(url, "avateer-net record");
  if (!c) return fail(c.error());
  auto pattern = net::room_pattern(room);
  if (!pattern) return fail(pattern.error());
  auto r = net::Recorder::start(*c->client, {*pattern}, out);
  if (!r) return fail(r.error());
  wait_for(seconds, [&] { std::cerr << "\r" << r->stats().messages << " messages" << std::flush; });
  auto done = r->stop();
  if (!done) return fail(done.error());
  std::cerr << "\n";
  std::cout << "recorded " << done->messages << " messages (" << done->bytes << " bytes) of room " << room << " to " << out << "\n";
  return 0;
}

int replay(const std::string& url, const std::string& file, const std::string& room, double speed, bool loop) {
  auto rec = schema::read_recording(file);
  if (!rec) return fail(rec.error());
  auto c = connect(url, "avateer-net replay");
  if (!c) return fail(c.error());
  std::stop_source stop;
  std::jthread watcher([&](std::stop_token t) {
    while (!t.stop_requested() && !stop_requested().load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    stop.request_stop();
  });
  net::ReplayOptions o;
  o.room = room;
  o.speed = speed;
  o.loop = loop;
  o.stop = stop.get_token();
  auto r = net::replay(*c->client, *rec, o);
  watcher.request_stop();
  if (!r) return fail(r.error());
  std::cout << "replayed " << r->messages << " messages in " << std::chrono::duration<double>(r->elapsed).count() << " s"
            << (room.empty() ? "" : " into room " + room) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-net: the channels of a room over NATS (serve, who, stats, record, replay), and recordings (dump, merge)"};
  app.require_subcommand(1);
  std::string url, room, config, out, file;
  double seconds = 0, timeout = 0.5, speed = 1;
  bool loop = false;
  auto* sv = app.add_subcommand("serve", "Run nats-server with a config file, or the shared local server of this machine");
  sv->add_option("--config", config, "A nats-server config (see net/configs/)");
  auto* wh = app.add_subcommand("who", "List the live publishers of a room");
  auto* st = app.add_subcommand("stats", "Per-channel rate, loss, skips and latency of a room, every second");
  auto* rc = app.add_subcommand("record", "Record a room's channels to a file");
  auto* rp = app.add_subcommand("replay", "Publish a recording with its original timing");
  for (CLI::App* sub : {wh, st, rc, rp}) sub->add_option("--url", url, "The NATS server or cluster (default: the shared local server)");
  for (CLI::App* sub : {wh, st, rc}) sub->add_option("--room", room, "The room")->required();
  wh->add_option("--timeout", timeout, "Seconds to collect answers")->check(CLI::Range(0.01, 60.0));
  for (CLI::App* sub : {st, rc}) sub->add_option("--seconds", seconds, "Stop after this long (default: Ctrl+C)")->check(CLI::Range(0.0, 1e6));
  rc->add_option("--out", out, "The recording to write")->required();
  rp->add_option("file", file, "The recording")->required();
  rp->add_option("--room", room, "Replay into this room instead of the recorded one");
  rp->add_option("--speed", speed, "Playback rate")->check(CLI::Range(0.001, 1000.0));
  rp->add_flag("--loop", loop, "Start again at the end, until Ctrl+C");
  auto* dp = app.add_subcommand("dump", "Decode every message of a recording, and its assets, as JSON on stdout");
  dp->add_option("file", file, "The recording")->required();
  std::vector<std::filesystem::path> inputs;
  auto* mg = app.add_subcommand("merge", "Join recordings into one, each message at its wall-clock time");
  mg->add_option("inputs", inputs, "The recordings")->required();
  mg->add_option("--out", out, "The recording to write")->required();
  CLI11_PARSE(app, argc, argv);

  if (*dp) {
    auto json = apps::dump_recording_json(file);
    if (!json) return fail(json.error());
    std::cout << *json;
    return 0;
  }
  if (*mg) {
    if (Status s = apps::merge_recordings(inputs, out); !s) return fail(s.error());
    std::cout << "merged " << inputs.size() << " recordings into " << out << "\n";
    return 0;
  }

  install_stop_signals();
  if (*sv) return serve(config);
  if (*wh) return who(url, room, timeout);
  if (*st) return stats(url, room, seconds);
  if (*rc) return record(url, room, out, seconds);
  return replay(url, file, room, speed, loop);
}
