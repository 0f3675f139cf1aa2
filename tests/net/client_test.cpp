// Client through a real nats-server: raw messages, request/reply, failures, lifetimes, events.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <thread>

#include "net_fixture.h"

namespace avateer::net {
namespace {

using namespace testing;
using Bytes = std::vector<std::uint8_t>;
using Clock = std::chrono::steady_clock;

Bytes bytes_of(std::string_view s) { return Bytes(s.begin(), s.end()); }

struct Raw {
  std::string subject;
  Bytes data;
  bool operator==(const Raw&) const = default;
};

TEST_F(TwoClients, RawMessagesWithWildcards) {
  Inbox<Raw> inbox;
  auto sub = subscriber_->subscribe("x.>", [&](const MessageView& m) { inbox.push({std::string(m.subject), Bytes(m.data.begin(), m.data.end())}); });
  ASSERT_TRUE(sub) << sub.error().message();
  sync_subscriber();
  ASSERT_TRUE(publisher_->publish("x.a", bytes_of("one")));
  ASSERT_TRUE(publisher_->publish("x.b.c", {}));
  ASSERT_TRUE(publisher_->publish("y.a", bytes_of("not for us")));
  ASSERT_TRUE(publisher_->publish("x.a", bytes_of(std::string("\0\xff", 2))));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 3; }));
  sync_subscriber();
  EXPECT_EQ(inbox.snapshot(), (std::vector<Raw>{{"x.a", bytes_of("one")}, {"x.b.c", {}}, {"x.a", bytes_of(std::string("\0\xff", 2))}}));
  EXPECT_EQ(sub->stats(), (SubscriptionStats{.received = 3, .delivered = 3}));
}

TEST_F(TwoClients, BadSubjectsAreRefusedLocally) {
  for (const char* s : {"", "a b", "a.*", "a.>", "a..b", "a\r\nPUB b 1"}) {
    auto r = publisher_->publish(s, bytes_of("x"));
    ASSERT_FALSE(r) << s;
    EXPECT_EQ(r.error().kind(), ErrorKind::kInvalid);
  }
  EXPECT_FALSE(subscriber_->subscribe("a..b", [](const MessageView&) {}));
  EXPECT_FALSE(subscriber_->subscribe("a.>.b", [](const MessageView&) {}));
  EXPECT_FALSE(subscriber_->subscribe("a", nullptr));
  EXPECT_FALSE(subscriber_->subscribe(std::span<const std::string>(), [](const MessageView&) {}));
}

TEST_F(TwoClients, RequestAndReply) {
  auto server = subscriber_->serve("avateer.test.rpc", [](const MessageView& m) {
    Bytes r(m.data.rbegin(), m.data.rend());
    r.push_back('!');
    return r;
  });
  ASSERT_TRUE(server) << server.error().message();
  sync_subscriber();
  auto reply = publisher_->request("avateer.test.rpc", bytes_of("abc"), std::chrono::milliseconds(2000));
  ASSERT_TRUE(reply) << reply.error().message();
  EXPECT_EQ(reply.value(), bytes_of("cba!"));
  auto empty = publisher_->request("avateer.test.rpc", {}, std::chrono::milliseconds(2000));
  ASSERT_TRUE(empty) << empty.error().message();
  EXPECT_EQ(empty.value(), bytes_of("!"));
  // A plain publish (no reply subject) is not a request.
  ASSERT_TRUE(publisher_->publish("avateer.test.rpc", bytes_of("x")));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return server->stats().received >= 3; }));
  EXPECT_EQ(server->stats(), (SubscriptionStats{.received = 3, .delivered = 2, .malformed = 1}));
}

// The server answers "no responders" at once; the error says so, and is not the timeout's ("no reply
// within ... ms"), so the request did not wait out its timeout. (How fast is for bench/.)
TEST_F(TwoClients, RequestWithoutResponderFailsAtOnce) {
  auto r = publisher_->request("avateer.test.nobody", bytes_of("?"), std::chrono::milliseconds(3000));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().what().find("no reply within"), std::string::npos) << r.error().message();
  EXPECT_EQ(r.error().kind(), ErrorKind::kIo);
  EXPECT_EQ(r.error().source(), "avateer.test.nobody");
  EXPECT_NE(r.error().what().find("no responder"), std::string::npos) << r.error().message();
}

TEST_F(TwoClients, RequestTimesOutWhenTheResponderIsSlow) {
  auto slow = subscriber_->serve("avateer.test.slow", [](const MessageView&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    return Bytes{1};
  });
  ASSERT_TRUE(slow);
  sync_subscriber();
  const auto t0 = Clock::now();
  auto r = publisher_->request("avateer.test.slow", bytes_of("?"), std::chrono::milliseconds(100));
  const auto took = Clock::now() - t0;
  ASSERT_FALSE(r);
  EXPECT_GE(took, std::chrono::milliseconds(90));  // it waited for the reply (the message says it gave up)
  EXPECT_NE(r.error().what().find("no reply within 100 ms"), std::string::npos) << r.error().message();
}

TEST(Client, ConnectionRefusedFailsFastWithTheUrl) {
  auto port = pick_free_port();
  ASSERT_TRUE(port);
  const std::string url = "nats://127.0.0.1:" + std::to_string(port.value());
  // A refusal ends the attempt: it does not wait out the connect timeout, an hour here, far past
  // the test's own CTest timeout (which would fail it). How fast is for bench/.
  auto c = Client::connect(url, {.connect_timeout = std::chrono::hours(1)});
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().kind(), ErrorKind::kIo);
  EXPECT_EQ(c.error().source(), url);
  EXPECT_NE(c.error().what().find("connect"), std::string::npos) << c.error().message();
}

// A socket that accepts TCP connections (the kernel's backlog) but never says INFO.
TEST(Client, SilentServerTimesOutAfterConnectTimeout) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 4), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const std::string url = "nats://127.0.0.1:" + std::to_string(ntohs(addr.sin_port));
  const auto t0 = Clock::now();
  auto c = Client::connect(url, {.connect_timeout = std::chrono::milliseconds(300)});
  const auto took = Clock::now() - t0;
  ::close(fd);
  ASSERT_FALSE(c);
  EXPECT_GE(took, std::chrono::milliseconds(250));    // it waited for the greeting
  EXPECT_LT(took, std::chrono::milliseconds(30000));  // and gave up (a hang check, not a speed)
  EXPECT_EQ(c.error().source(), url);
  EXPECT_NE(c.error().what().find("timeout 300 ms"), std::string::npos) << c.error().message();
}

TEST_F(TwoClients, ResetStopsDelivery) {
  std::atomic<int> calls{0};
  auto sub = subscriber_->subscribe("r.x", [&](const MessageView&) { calls.fetch_add(1); });
  ASSERT_TRUE(sub);
  sync_subscriber();
  ASSERT_TRUE(publisher_->publish("r.x", bytes_of("1")));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return calls.load() == 1; }));
  sub->reset();
  EXPECT_FALSE(sub->active());
  EXPECT_EQ(sub->stats(), SubscriptionStats{});  // an empty handle
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(publisher_->publish("r.x", bytes_of("more")));
  sync_publisher();
  sync_subscriber();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(calls.load(), 1);
}

TEST_F(TwoClients, MovedSubscriptionKeepsDelivering) {
  std::atomic<int> calls{0};
  Subscription kept;
  EXPECT_FALSE(kept.active());
  {
    auto sub = subscriber_->subscribe("m.x", [&](const MessageView&) { calls.fetch_add(1); });
    ASSERT_TRUE(sub);
    kept = std::move(sub).value();
  }
  EXPECT_TRUE(kept.active());
  sync_subscriber();
  ASSERT_TRUE(publisher_->publish("m.x", bytes_of("1")));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return calls.load() == 1; }));
  EXPECT_EQ(kept.stats().delivered, 1u);
}

TEST_F(TwoClients, ACallbackMayResetItsOwnSubscription) {
  std::atomic<int> calls{0};
  std::atomic<bool> reset_done{false};
  Subscription sub;
  auto made = subscriber_->subscribe("self.x", [&](const MessageView&) {
    calls.fetch_add(1);
    sub.reset();
    reset_done = true;  // the test thread does not touch `sub` until it sees this
  });
  ASSERT_TRUE(made);
  sub = std::move(made).value();
  sync_subscriber();
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(publisher_->publish("self.x", bytes_of("x")));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return reset_done.load(); }));
  EXPECT_FALSE(sub.active());
  sync_subscriber();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(calls.load(), 1);
}

TEST_F(TwoClients, ASubscriptionMayOutliveItsClient) {
  std::atomic<int> calls{0};
  auto sub = subscriber_->subscribe("o.x", [&](const MessageView&) { calls.fetch_add(1); });
  ASSERT_TRUE(sub);
  sync_subscriber();
  ASSERT_TRUE(publisher_->publish("o.x", bytes_of("1")));
  sync_publisher();
  ASSERT_TRUE(wait_until([&] { return calls.load() == 1; }));
  subscriber_.reset();  // closes the connection under the live subscription
  EXPECT_TRUE(sub->active());
  EXPECT_EQ(sub->stats().delivered, 1u);
  ASSERT_TRUE(publisher_->publish("o.x", bytes_of("2")));
  sync_publisher();
  sub->reset();
  EXPECT_EQ(calls.load(), 1);
}

TEST_F(TwoClients, SlowConsumerDropsAreCounted) {
  // The callback blocks until released; the guard releases it on every way out of the test, so
  // that ~Subscription (which waits for a running callback) cannot hang.
  struct Gate {
    std::mutex mu;
    std::condition_variable cv;
    bool open = false;
    void release() {
      {
        std::lock_guard lock(mu);
        open = true;
      }
      cv.notify_all();
    }
    void wait() {
      std::unique_lock lock(mu);
      cv.wait(lock, [&] { return open; });
    }
  } gate;
  struct Releaser {
    Gate& g;
    ~Releaser() { g.release(); }
  };
  Inbox<ConnectionEvent> events;
  auto slow = Client::connect(server_->url(), {.name = "slow", .on_event = [&](const ConnectionEvent& e) { events.push(e); }});
  ASSERT_TRUE(slow) << slow.error().message();
  std::atomic<int> calls{0};
  SubscribeOptions o;
  o.pending_messages_limit = 5;
  auto sub = slow->subscribe(
      "slow.x",
      [&](const MessageView&) {
        calls.fetch_add(1);
        gate.wait();
      },
      o);
  ASSERT_TRUE(sub);
  const Releaser releaser{gate};  // destroyed before `sub`
  ASSERT_TRUE(slow->flush(std::chrono::milliseconds(2000)));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(publisher_->publish("slow.x", bytes_of("frame")));
  sync_publisher();
  // One message is in the callback, five wait in libnats's queue, the rest are dropped (44, or
  // 45 when the sixth arrived before the first was taken off the queue).
  ASSERT_TRUE(wait_until([&] { return sub->stats().dropped >= 44; })) << sub->stats().dropped;
  gate.release();
  ASSERT_TRUE(wait_until([&] { return sub->stats().received + sub->stats().dropped == 50; }));
  const SubscriptionStats st = sub->stats();
  EXPECT_GE(st.dropped, 44u);
  EXPECT_LE(st.dropped, 45u);
  EXPECT_EQ(st.delivered, st.received);
  EXPECT_EQ(calls.load(), static_cast<int>(st.received));
  // libnats reported the slow consumer as a connection event.
  ASSERT_TRUE(wait_until([&] { return events.size() >= 1; }));
  EXPECT_EQ(events.snapshot().front().kind, ConnectionEventKind::kError);
  EXPECT_NE(events.snapshot().front().what.find("Slow Consumer"), std::string::npos) << events.snapshot().front().what;
}

// Regression: libnats 3.4.1 posts its slow-consumer event without a reference to the
// subscription; reading the subscription in that event crashed once it had been destroyed.
TEST_F(TwoClients, SlowConsumerEventAfterTheSubscriptionIsGone) {
  for (int round = 0; round < 20; ++round) {
    SubscribeOptions o;
    o.pending_messages_limit = 1;
    auto sub = subscriber_->subscribe(
        "gone.x", [](const MessageView&) { std::this_thread::sleep_for(std::chrono::milliseconds(2)); }, o);
    ASSERT_TRUE(sub);
    sync_subscriber();
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(publisher_->publish("gone.x", bytes_of("x")));
    sync_publisher();
    sync_subscriber();
    EXPECT_GT(sub->stats().dropped, 0u);
    sub->reset();  // the slow-consumer event may still be queued for libnats's event thread
  }
}

// Connection events through a crash and a restart of the server (kill -9, same port).
TEST(Client, ReconnectsAfterTheServerIsKilledAndRestarted) {
  auto server = LocalServer::start(server_options());
  ASSERT_TRUE(server) << server.error().message();
  Inbox<ConnectionEvent> events;
  ClientOptions o;
  o.name = "reconnecting";
  o.reconnect.initial_delay = std::chrono::milliseconds(20);
  o.reconnect.max_delay = std::chrono::milliseconds(100);
  o.reconnect.jitter = std::chrono::milliseconds(5);
  o.on_event = [&](const ConnectionEvent& e) { events.push(e); };
  auto has = [&](ConnectionEventKind k) {
    const auto v = events.snapshot();
    return std::any_of(v.begin(), v.end(), [&](const ConnectionEvent& e) { return e.kind == k; });
  };
  std::atomic<int> calls{0};
  {
    auto client = Client::connect(server->url(), o);
    ASSERT_TRUE(client) << client.error().message();
    auto sub = client->subscribe("rc.x", [&](const MessageView&) { calls.fetch_add(1); });
    ASSERT_TRUE(sub);
    ASSERT_TRUE(client->flush(std::chrono::milliseconds(2000)));

    server->kill();
    ASSERT_TRUE(wait_until([&] { return has(ConnectionEventKind::kDisconnected); }));
    EXPECT_FALSE(client->connected());
    ASSERT_TRUE(server->restart()) << server->read_log().value();
    ASSERT_TRUE(wait_until([&] { return has(ConnectionEventKind::kReconnected); }));
    EXPECT_TRUE(client->connected());
    ASSERT_TRUE(client->flush(std::chrono::milliseconds(2000)));  // the subscription is restored

    auto other = Client::connect(server->url());
    ASSERT_TRUE(other);
    ASSERT_TRUE(other->publish("rc.x", bytes_of("after restart")));
    ASSERT_TRUE(other->flush(std::chrono::milliseconds(2000)));
    ASSERT_TRUE(wait_until([&] { return calls.load() == 1; }));
  }
  // ~Client waited for the closed event, and nothing came after it.
  const auto v = events.snapshot();
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v.back().kind, ConnectionEventKind::kClosed);
  EXPECT_EQ(v.front().kind, ConnectionEventKind::kDisconnected);
}

TEST(Client, GivesUpAfterMaxReconnectAttempts) {
  auto server = LocalServer::start(server_options());
  ASSERT_TRUE(server) << server.error().message();
  Inbox<ConnectionEventKind> events;
  ClientOptions o;
  o.reconnect.max_attempts = 2;
  o.reconnect.initial_delay = std::chrono::milliseconds(20);
  o.reconnect.jitter = std::chrono::milliseconds(0);
  o.on_event = [&](const ConnectionEvent& e) { events.push(e.kind); };
  auto client = Client::connect(server->url(), o);
  ASSERT_TRUE(client);
  server->kill();
  ASSERT_TRUE(wait_until([&] {
    const auto v = events.snapshot();
    return !v.empty() && v.back() == ConnectionEventKind::kClosed;
  }));
  EXPECT_FALSE(client->connected());
  auto r = client->publish("after.close", bytes_of("x"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind(), ErrorKind::kIo);
  EXPECT_FALSE(client->flush(std::chrono::milliseconds(100)));
  EXPECT_FALSE(client->subscribe("after.close", [](const MessageView&) {}));
}

}  // namespace
}  // namespace avateer::net
