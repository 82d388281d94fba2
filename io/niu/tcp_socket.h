// TCP sockets for the NIU link: loopback unless another address is asked for, non-blocking,
// no SIGPIPE, Nagle off (dose slices and beam edits are latency-bound).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace vista::net {

inline constexpr uint16_t kDefaultPort = 18944;  // OpenIGTLink's registered port

struct Endpoint {
  std::string host = "127.0.0.1";
  uint16_t port = kDefaultPort;
  std::string text() const { return host + ":" + std::to_string(port); }
};
// "HOST:PORT", "HOST" or ":PORT"; throws InputError naming `where` for a bad port.
Endpoint parse_endpoint(std::string_view text, const std::string& where);
bool is_loopback(const Endpoint& e);

// An owned file descriptor.
class Socket {
 public:
  Socket() = default;
  explicit Socket(int fd) : fd_(fd) {}
  Socket(Socket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  Socket& operator=(Socket&& o) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  ~Socket() { close(); }
  int fd() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  void close();

 private:
  int fd_ = -1;
};

// Throws InputError with the system's reason when the address cannot be bound.
Socket listen_tcp(const Endpoint& e);
uint16_t local_port(const Socket& s);
// A pending connection, or an invalid socket when none is waiting.
Socket accept_tcp(const Socket& listener, std::string* peer);
// Connects within `timeout_ms`; an invalid socket and the reason in *why on failure.
Socket connect_tcp(const Endpoint& e, int timeout_ms, std::string* why);

// Caps the kernel's send buffer for one socket (memory per peer stays bounded).
void set_send_buffer(const Socket& s, int bytes);

enum class Io { ok, would_block, closed, error };
struct IoResult {
  Io status;
  size_t bytes;
  int error;  // errno for Io::error
};
IoResult read_some(const Socket& s, std::span<uint8_t> into);
IoResult write_some(const Socket& s, std::span<const uint8_t> from);

// An eventfd another thread signals to wake a poll() loop.
class Wakeup {
 public:
  Wakeup();
  void signal() const;
  void drain() const;
  int fd() const { return fd_.fd(); }

 private:
  Socket fd_;
};

}  // namespace vista::net
