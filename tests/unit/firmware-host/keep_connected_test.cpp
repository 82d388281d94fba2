// The links' connect-and-retry loop: a peer that accepts and closes at once is tried again once
// an interval, not in a tight loop; a refused connection is logged once however often it is
// tried; stop() cuts a long wait short.
#include "firmware-host/dose_link/keep_connected.h"

#include <gtest/gtest.h>
#include <poll.h>

#include <array>
#include <chrono>
#include <mutex>
#include <vector>

namespace vista {
namespace {

// Reads until the peer closes the connection or the thread is stopped.
void read_until_closed(net::Socket& s, const LinkThread& link) {
  std::array<uint8_t, 64> sink;
  while (link.running()) {
    pollfd p{s.fd(), POLLIN, 0};
    poll(&p, 1, 100);
    const net::IoResult r = net::read_some(s, sink);
    if (r.status == net::Io::closed || r.status == net::Io::error) return;
  }
}

TEST(KeepConnected, APeerThatClosesAtOnceIsTriedAgainOnceAnInterval) {
  net::Socket listener = net::listen_tcp({"127.0.0.1", 0});
  std::atomic<int> sessions{0};
  LinkThread link;
  link.start([&] {
    keep_connected({"127.0.0.1", net::local_port(listener)}, {1000, 100}, link.flag(), link.wake(),
                   {}, [&](net::Socket& s) {
                     ++sessions;
                     read_until_closed(s, link);
                   });
  });
  int accepted = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1000);
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{listener.fd(), POLLIN, 0};
    poll(&p, 1, 10);
    std::string who;
    net::Socket c = net::accept_tcp(listener, &who);
    if (c.valid()) ++accepted;  // and closed as it goes out of scope
  }
  link.stop();
  // One try at the start and one after each 100 ms pause: about 10 in a second. Without the
  // pause the loop reconnects thousands of times.
  EXPECT_GE(accepted, 2);
  EXPECT_LE(accepted, 12);
  EXPECT_LE(sessions.load(), 12);
}

TEST(KeepConnected, ARefusedPeerIsLoggedOnceAndStopCutsTheWaitShort) {
  uint16_t port;
  {
    net::Socket closed = net::listen_tcp({"127.0.0.1", 0});
    port = net::local_port(closed);
  }  // nothing listens there now
  std::mutex m;
  std::vector<std::string> lines;
  std::atomic<int> sessions{0};
  LinkThread link;
  link.start([&] {
    keep_connected(
        {"127.0.0.1", port}, {1000, 20}, link.flag(), link.wake(),
        [&](const std::string& line) {
          std::lock_guard<std::mutex> g(m);
          lines.push_back(line);
        },
        [&](net::Socket&) { ++sessions; });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // about 15 tries
  link.stop();
  EXPECT_EQ(sessions.load(), 0);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("retrying every 20 ms"), std::string::npos) << lines[0];

  // A wait of an hour between tries still ends as soon as the thread is stopped.
  LinkThread patient;
  patient.start([&] {
    keep_connected({"127.0.0.1", port}, {1000, 3'600'000}, patient.flag(), patient.wake(), {},
                   [](net::Socket&) {});
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto t0 = std::chrono::steady_clock::now();
  patient.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
}

}  // namespace
}  // namespace vista
