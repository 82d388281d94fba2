// The connect-and-retry loop of a link's client thread (the dose link, a PlusServer source):
// connect, run the session until it ends, retry every reconnect interval (after a session
// that ended too), each new reason for failing logged once.
#pragma once

#include <atomic>
#include <functional>
#include <thread>

#include "firmware-host/dose_link/dose_server.h"
#include "io/niu/tcp_socket.h"

namespace vista {

struct Reconnect {
  int connect_timeout_ms = 1000;
  int interval_ms = 250;
};

// A link's client thread: its stop flag and the wake-up that cuts its waits short.
class LinkThread {
 public:
  ~LinkThread() { stop(); }
  void start(std::function<void()> body);  // nothing when already running
  void stop();                             // clears the flag, wakes the thread, joins it
  bool running() const { return running_.load(); }
  const std::atomic<bool>& flag() const { return running_; }
  const net::Wakeup& wake() const { return wake_; }

 private:
  std::atomic<bool> running_{false};
  net::Wakeup wake_;
  std::thread thread_;
};

// Returns once `running` is false; `wake` cuts a wait between tries short.
void keep_connected(const net::Endpoint& peer, Reconnect r, const std::atomic<bool>& running,
                    const net::Wakeup& wake, const LinkLog& log,
                    const std::function<void(net::Socket&)>& session);

}  // namespace vista
