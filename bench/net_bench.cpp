// bench_net: avateer's channels (net/) against raw libnats in the same run, on a private
// nats-server on loopback (Debian's). Three measurements:
//   1. publish-to-callback latency, p50 and p99, for FaceFrames of the default template (1,386
//      landmarks) and for SkeletonFrames: ours = Client::publish_face/body (encoding included) to a
//      typed subscription's callback (verification and decoding included); raw = the same encoded
//      bytes through natsConnection_Publish to a natsConnection_Subscribe callback. Paced at
//      500 Hz, in interleaved blocks so both see the same machine.
//   2. fan-out: 100 channels x 30 Hz x 10 subscribers for --seconds (default 60), 500-landmark
//      FaceFrames; ours through typed subscriptions into latest-wins mailboxes drained by a 60 Hz
//      render loop per subscriber (loss, skips, p99 latency), raw through plain callbacks (loss,
//      p99 latency).
//   3. bytes per FaceFrame against face size, and the RMS error after dequantisation.
// Usage: bench_net [--seconds N] [--skip-fanout]
#include <nats/nats.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/posing.h"
#include "avateer/data_schema/wire.h"
#include "avateer/net/client.h"
#include "avateer/net/server.h"
#include "avateer/net/stream_stats.h"
#include "net_bench.h"

using namespace avateer;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0, Clock::time_point t1) { return std::chrono::duration<double, std::milli>(t1 - t0).count(); }

// The default template posed frontally, `size_px` across, as a FaceFrame; `n` landmarks (every
// k-th vertex when n is below the template's count).
schema::FaceFrame face_frame(const face::FaceTemplate& t, int n, double size_px) {
  face::FaceState s;
  s.camera.model = schema::CameraModel::kWeakPerspective;
  const double width = t.neutral.col(0).maxCoeff() - t.neutral.col(0).minCoeff();
  s.camera.focal_px = size_px / width;
  s.camera.principal_px = {640, 360};
  s.pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const Eigen::MatrixX2d all = face::pose_face(t, s).value().landmarks;
  schema::FaceFrame f;
  f.user = "u0";
  f.image_width = 1280;
  f.image_height = 720;
  f.template_id = t.manifest.id;
  f.landmarks.resize(n, 2);
  for (int i = 0; i < n; ++i) f.landmarks.row(i) = all.row(static_cast<Eigen::Index>(i) * all.rows() / n);
  f.head_pose = schema::HeadPose{Eigen::Quaternionf::Identity(), {0.0f, 0.0f, -0.6f}};
  f.weights = {{"AU12_L", 0.25f}, {"AU26", 0.5f}};
  f.fit_quality = 0.9f;
  return f;
}

schema::SkeletonFrame skeleton_frame() {
  schema::SkeletonFrame f;
  f.user = "u0";
  for (int j = 0; j < schema::kSkeletonJointCount; ++j) {
    f.joints[static_cast<std::size_t>(j)].position = Eigen::Vector3f(0.1f * j, 1.0f, 2.0f);
  }
  return f;
}

struct Pair {
  net::LatencySummary ours, raw;
};

// 1. Latency of one message type, ours against raw, `blocks` interleaved blocks of `per_block`.
template <class Frame, class Publish, class Subscribe>
Pair latency(const std::string& url, const std::string& subject, Frame frame, const std::vector<std::uint8_t>& encoded, Publish publish,
             Subscribe subscribe, int blocks, int per_block) {
  std::vector<double> ours, raw;
  auto pub = net::Client::connect(url).value();
  auto sub = net::Client::connect(url).value();
  std::vector<Clock::time_point> sent(static_cast<std::size_t>(per_block));
  std::atomic<int> got{0};
  std::vector<double>* sink = &ours;
  auto subscription = subscribe(sub, [&](std::uint64_t seq) {
    const auto now = Clock::now();
    if (seq < sent.size()) sink->push_back(ms_since(sent[seq], now));
    got.fetch_add(1);
  });
  natsConnection* raw_pub = nullptr;
  natsConnection* raw_sub = nullptr;
  natsConnection_ConnectTo(&raw_pub, url.c_str());
  natsConnection_ConnectTo(&raw_sub, url.c_str());
  struct RawState {
    std::vector<Clock::time_point>* sent;
    std::vector<double>* out;
    std::atomic<int>* got;
    std::size_t next = 0;
  } rs{&sent, &raw, &got};
  natsSubscription* raw_s = nullptr;
  natsConnection_Subscribe(
      &raw_s, raw_sub, (subject + ".raw").c_str(),
      [](natsConnection*, natsSubscription*, natsMsg* m, void* c) {
        auto* s = static_cast<RawState*>(c);
        const auto now = Clock::now();
        if (s->next < s->sent->size()) s->out->push_back(ms_since((*s->sent)[s->next], now));
        ++s->next;
        s->got->fetch_add(1);
        natsMsg_Destroy(m);
      },
      &rs);
  (void)sub.flush(std::chrono::milliseconds(2000));
  natsConnection_Flush(raw_sub);
  const auto period = std::chrono::microseconds(2000);  // 500 Hz
  for (int b = 0; b < blocks; ++b) {
    for (int side = 0; side < 2; ++side) {
      got = 0;
      rs.next = 0;
      sink = &ours;
      auto next = Clock::now();
      for (int i = 0; i < per_block; ++i) {
        std::this_thread::sleep_until(next);
        next += period;
        sent[static_cast<std::size_t>(i)] = Clock::now();
        if (side == 0) {
          frame.sequence = static_cast<std::uint64_t>(i);
          publish(pub, frame);
        } else {
          natsConnection_Publish(raw_pub, (subject + ".raw").c_str(), encoded.data(), static_cast<int>(encoded.size()));
        }
      }
      const auto deadline = Clock::now() + std::chrono::seconds(5);
      while (got.load() < per_block && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  natsSubscription_Unsubscribe(raw_s);
  natsSubscription_Destroy(raw_s);
  natsConnection_Destroy(raw_pub);
  natsConnection_Destroy(raw_sub);
  return {net::summarize_latencies(ours), net::summarize_latencies(raw)};
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60;
  bool fanout = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::atof(argv[++i]);
    if (std::strcmp(argv[i], "--skip-fanout") == 0) fanout = false;
  }
  auto server = net::LocalServer::start({.max_payload_bytes = 8 << 20});
  if (!server) {
    std::fprintf(stderr, "%s\n", server.error().message().c_str());
    return 1;
  }
  const std::string url = server->url();
  const face::FaceTemplate t = face::generate_default_template();

  std::printf("== 1. publish-to-callback latency, 500 Hz, %s (ms)\n", url.c_str());
  std::printf("%-34s %8s %8s %8s %8s %8s %8s\n", "", "ours p50", "raw p50", "ours p99", "raw p99", "p99 ratio", "bytes");
  {
    const schema::FaceFrame f = face_frame(t, t.vertex_count(), 300);
    const auto bytes = schema::encode_face_frame(f).value();
    auto publish = [](net::Client& c, const schema::FaceFrame& fr) { (void)c.publish_face("bench", fr); };
    auto subscribe = [](net::Client& c, std::function<void(std::uint64_t)> on) {
      return c.subscribe_face({"bench"}, [on](const net::Channel&, schema::FaceFrame fr) { on(fr.sequence); }).value();
    };
    const Pair p = latency(url, "avateer.bench.u0.face", f, bytes, publish, subscribe, 4, 500);
    std::printf("%-34s %8.3f %8.3f %8.3f %8.3f %8.2fx %8zu\n", "FaceFrame, default template (1386)", p.ours.p50_ms, p.raw.p50_ms, p.ours.p99_ms,
                p.raw.p99_ms, p.ours.p99_ms / p.raw.p99_ms, bytes.size());
  }
  {
    const schema::SkeletonFrame f = skeleton_frame();
    const auto bytes = schema::encode_skeleton_frame(f).value();
    auto publish = [](net::Client& c, const schema::SkeletonFrame& fr) { (void)c.publish_body("bench", fr); };
    auto subscribe = [](net::Client& c, std::function<void(std::uint64_t)> on) {
      return c.subscribe_body({"bench"}, [on](const net::Channel&, schema::SkeletonFrame fr) { on(fr.sequence); }).value();
    };
    const Pair p = latency(url, "avateer.bench.u0.body", f, bytes, publish, subscribe, 4, 500);
    std::printf("%-34s %8.3f %8.3f %8.3f %8.3f %8.2fx %8zu\n", "SkeletonFrame (17 joints)", p.ours.p50_ms, p.raw.p50_ms, p.ours.p99_ms, p.raw.p99_ms,
                p.ours.p99_ms / p.raw.p99_ms, bytes.size());
  }

  std::printf("\n== 3. bytes per FaceFrame (quantised to at most 0.05 px RMS per coordinate)\n");
  std::printf("%10s %10s %10s %12s\n", "landmarks", "face px", "bytes", "RMS px");
  for (int n : {68, 500, t.vertex_count()}) {
    for (double size : {100.0, 200.0, 300.0, 600.0}) {
      const schema::FaceFrame f = face_frame(t, n, size);
      const auto bytes = schema::encode_face_frame(f).value();
      const auto back = schema::decode_face_frame(bytes, "bench").value();
      const double rms = std::sqrt((back.landmarks - f.landmarks).array().square().mean());
      std::printf("%10d %10.0f %10zu %12.4f\n", n, size, bytes.size(), rms);
    }
  }

  if (fanout) {
    std::printf("\n== 2. fan-out: 100 channels x 30 Hz x 10 subscribers, %.0f s each, 500-landmark FaceFrames\n", seconds);
    const schema::FaceFrame f = face_frame(t, 500, 300);
    const FanoutResult ours = fanout_ours(url, f, seconds);
    const FanoutResult raw = fanout_raw(url, schema::encode_face_frame(f).value(), seconds);
    std::printf("%-6s %10s %10s %8s %8s %8s %8s\n", "", "expected", "received", "lost", "skipped", "p50 ms", "p99 ms");
    for (const auto& [name, r] : {std::pair{"ours", ours}, std::pair{"raw", raw}}) {
      std::printf("%-6s %10llu %10llu %8llu %8llu %8.3f %8.3f\n", name, static_cast<unsigned long long>(r.expected),
                  static_cast<unsigned long long>(r.received), static_cast<unsigned long long>(r.lost), static_cast<unsigned long long>(r.skipped),
                  r.latency.p50_ms, r.latency.p99_ms);
    }
    std::printf("p99 ratio ours / raw: %.2fx\n", ours.latency.p99_ms / raw.latency.p99_ms);
  }
  return 0;
}
