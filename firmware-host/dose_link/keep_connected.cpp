// Retrying with a poll on the wake-up so stop() never waits out an interval.
#include "firmware-host/dose_link/keep_connected.h"

#include <poll.h>

#include <string>

namespace vista {

void LinkThread::start(std::function<void()> body) {
  if (running_.exchange(true)) return;
  thread_ = std::thread(std::move(body));
}

void LinkThread::stop() {
  if (!running_.exchange(false)) return;
  wake_.signal();
  thread_.join();
}

void keep_connected(const net::Endpoint& peer, Reconnect r, const std::atomic<bool>& running,
                    const net::Wakeup& wake, const LinkLog& log,
                    const std::function<void(net::Socket&)>& session) {
  std::string last_failure;
  auto pause = [&] {
    pollfd p{wake.fd(), POLLIN, 0};
    poll(&p, 1, r.interval_ms);
    wake.drain();
  };
  while (running) {
    std::string why;
    net::Socket s = net::connect_tcp(peer, r.connect_timeout_ms, &why);
    if (!s.valid()) {
      if (why != last_failure && log)
        log(why + "; retrying every " + std::to_string(r.interval_ms) + " ms");
      last_failure = why;
      pause();
      continue;
    }
    last_failure.clear();
    session(s);
    // A peer that accepts and closes at once (or is shutting down) is not hammered.
    if (running) pause();
  }
}

}  // namespace vista
