// bench_net's fan-out (net_bench.h): 100 channels x 30 Hz x 10 subscribers, ours and raw libnats.
#include <nats/nats.h>

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <thread>

#include "avateer/net/client.h"
#include "net_bench.h"

using namespace avateer;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kRing = 4096;  // send times kept per channel (raw side), by sequence

std::string user_of(int channel) { return "u" + std::to_string(channel); }

// Runs `tick(publisher, now)` for each publisher at kFanoutHz until `seconds` pass.
template <class Tick>
std::uint64_t run_publishers(double seconds, Tick tick) {
  std::atomic<std::uint64_t> published{0};
  std::vector<std::jthread> threads;
  for (int p = 0; p < kFanoutPublishers; ++p) {
    threads.emplace_back([&, p] {
      const auto start = Clock::now();
      auto next = start;
      const auto period = std::chrono::nanoseconds(1'000'000'000 / kFanoutHz);
      while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
        std::this_thread::sleep_until(next);
        next += period;
        published += tick(p);
      }
    });
  }
  threads.clear();
  return published.load();
}

}  // namespace

FanoutResult fanout_ours(const std::string& url, const schema::FaceFrame& frame, double seconds) {
  std::vector<net::Client> subs;
  std::vector<std::unique_ptr<net::StreamStats>> stats;
  std::vector<std::unique_ptr<net::LatestWins<schema::FaceFrame>>> boxes;
  std::vector<net::Subscription> handles;
  for (int s = 0; s < kFanoutSubscribers; ++s) {
    subs.push_back(net::Client::connect(url).value());
    stats.push_back(std::make_unique<net::StreamStats>());
    boxes.push_back(std::make_unique<net::LatestWins<schema::FaceFrame>>());
  }
  for (int s = 0; s < kFanoutSubscribers; ++s) {
    net::StreamStats* st = stats[static_cast<std::size_t>(s)].get();
    auto* box = boxes[static_cast<std::size_t>(s)].get();
    handles.push_back(subs[static_cast<std::size_t>(s)]
                          .subscribe_face({"fan"},
                                          [st, box](const net::Channel& ch, schema::FaceFrame f) {
                                            st->on_frame(ch, f.sequence, f.capture_time_ns, net::monotonic_ns(), 0);
                                            const net::Channel c = ch;
                                            if (box->put(c, std::move(f))) st->on_skip(c);
                                          })
                          .value());
    (void)subs[static_cast<std::size_t>(s)].flush(std::chrono::milliseconds(2000));
  }
  // Each subscriber's render loop: 60 Hz, takes the newest frame of every channel.
  std::atomic<bool> rendering{true};
  std::vector<std::jthread> renderers;
  for (int s = 0; s < kFanoutSubscribers; ++s) {
    renderers.emplace_back([&, s] {
      auto next = Clock::now();
      while (rendering.load()) {
        std::this_thread::sleep_until(next += std::chrono::microseconds(16667));
        (void)boxes[static_cast<std::size_t>(s)]->take_all();
      }
    });
  }
  std::vector<net::Client> pubs;
  for (int p = 0; p < kFanoutPublishers; ++p) pubs.push_back(net::Client::connect(url).value());
  std::array<std::uint64_t, kFanoutChannels> seq{};
  const std::uint64_t published = run_publishers(seconds, [&](int p) {
    std::uint64_t n = 0;
    schema::FaceFrame f = frame;
    for (int c = p; c < kFanoutChannels; c += kFanoutPublishers) {
      f.user = user_of(c);
      f.sequence = ++seq[static_cast<std::size_t>(c)];
      f.capture_time_ns = net::monotonic_ns();
      n += pubs[static_cast<std::size_t>(p)].publish_face("fan", f) ? 1 : 0;
    }
    return n;
  });
  for (auto& c : pubs) (void)c.flush(std::chrono::milliseconds(5000));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  rendering = false;
  renderers.clear();
  FanoutResult r;
  r.expected = published * kFanoutSubscribers;
  for (const auto& st : stats) {
    const net::ChannelStatistics t = st->total();
    r.received += t.frames;
    r.skipped += t.skipped;
  }
  // Latency: the worst subscriber's percentiles (each keeps its last 8192 samples per channel).
  double p50 = 0, p99 = 0;
  for (const auto& st : stats) {
    const auto t = st->total();
    p50 = std::max(p50, t.latency.p50_ms);
    p99 = std::max(p99, t.latency.p99_ms);
  }
  r.latency.p50_ms = p50;
  r.latency.p99_ms = p99;
  r.lost = r.expected > r.received ? r.expected - r.received : 0;
  return r;
}

FanoutResult fanout_raw(const std::string& url, const std::vector<std::uint8_t>& encoded, double seconds) {
  // Send times by channel and sequence (a ring), read by the subscribers' callbacks.
  auto sent = std::make_unique<std::array<std::array<std::atomic<std::int64_t>, kRing>, kFanoutChannels>>();
  struct Sub {
    natsConnection* nc = nullptr;
    natsSubscription* sub = nullptr;
    std::array<std::uint64_t, kFanoutChannels> count{};
    std::vector<double> latencies;
    std::uint64_t received = 0;
    decltype(sent.get()) times = nullptr;
  };
  std::vector<std::unique_ptr<Sub>> subs;
  for (int s = 0; s < kFanoutSubscribers; ++s) {
    auto sub = std::make_unique<Sub>();
    sub->times = sent.get();
    sub->latencies.reserve(1 << 20);
    natsConnection_ConnectTo(&sub->nc, url.c_str());
    natsConnection_Subscribe(
        &sub->sub, sub->nc, "avateer.fan.*.face",
        [](natsConnection*, natsSubscription*, natsMsg* m, void* c) {
          auto* s = static_cast<Sub*>(c);
          const std::int64_t now = net::monotonic_ns();
          const char* subject = natsMsg_GetSubject(m);  // avateer.fan.u<k>.face
          const int ch = std::atoi(subject + 13);
          if (ch >= 0 && ch < kFanoutChannels) {
            const std::uint64_t seq = ++s->count[static_cast<std::size_t>(ch)];
            const std::int64_t t0 = (*s->times)[static_cast<std::size_t>(ch)][seq % kRing].load();
            if (t0 > 0 && s->latencies.size() < s->latencies.capacity()) s->latencies.push_back(static_cast<double>(now - t0) * 1e-6);
          }
          ++s->received;
          natsMsg_Destroy(m);
        },
        sub.get());
    natsConnection_Flush(sub->nc);
    subs.push_back(std::move(sub));
  }
  std::vector<natsConnection*> pubs(kFanoutPublishers, nullptr);
  for (auto& p : pubs) natsConnection_ConnectTo(&p, url.c_str());
  std::array<std::uint64_t, kFanoutChannels> seq{};
  const std::uint64_t published = run_publishers(seconds, [&](int p) {
    std::uint64_t n = 0;
    for (int c = p; c < kFanoutChannels; c += kFanoutPublishers) {
      const std::uint64_t s = ++seq[static_cast<std::size_t>(c)];
      (*sent)[static_cast<std::size_t>(c)][s % kRing].store(net::monotonic_ns());
      const std::string subject = "avateer.fan." + user_of(c) + ".face";
      n += natsConnection_Publish(pubs[static_cast<std::size_t>(p)], subject.c_str(), encoded.data(), static_cast<int>(encoded.size())) == NATS_OK;
    }
    return n;
  });
  for (auto* p : pubs) natsConnection_FlushTimeout(p, 5000);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  FanoutResult r;
  r.expected = published * kFanoutSubscribers;
  double p50 = 0, p99 = 0;
  for (auto& s : subs) {
    natsSubscription_Unsubscribe(s->sub);
    natsSubscription_Destroy(s->sub);
    natsConnection_Destroy(s->nc);
    r.received += s->received;
    const auto l = net::summarize_latencies(s->latencies);
    p50 = std::max(p50, l.p50_ms);
    p99 = std::max(p99, l.p99_ms);
  }
  for (auto* p : pubs) natsConnection_Destroy(p);
  r.latency.p50_ms = p50;
  r.latency.p99_ms = p99;
  r.lost = r.expected > r.received ? r.expected - r.received : 0;
  return r;
}
