// POSIX TCP for the NIU link.
#include "io/niu/tcp_socket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

#include "core/error.h"

namespace vista::net {

Endpoint parse_endpoint(std::string_view text, const std::string& where) {
  Endpoint e;
  const size_t colon = text.rfind(':');
  const std::string_view host = colon == std::string_view::npos ? text : text.substr(0, colon);
  if (!host.empty()) e.host = std::string(host);
  if (colon != std::string_view::npos) {
    const std::string_view port = text.substr(colon + 1);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size() || value > 65535)
      throw InputError(where, "port '" + std::string(port) + "' is not a number from 0 to 65535");
    e.port = uint16_t(value);
  }
  return e;
}

bool is_loopback(const Endpoint& e) {
  return e.host == "localhost" || e.host.rfind("127.", 0) == 0 || e.host == "::1";
}

Socket& Socket::operator=(Socket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

void Socket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

namespace {
void configure(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

// Resolves numerically or by name (localhost), IPv4 or IPv6.
addrinfo* resolve(const Endpoint& e, bool passive, std::string* why) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = passive ? AI_PASSIVE : 0;
  addrinfo* list = nullptr;
  const std::string port = std::to_string(e.port);
  const int rc = getaddrinfo(e.host.c_str(), port.c_str(), &hints, &list);
  if (rc != 0) {
    *why = "cannot resolve " + e.host + ": " + gai_strerror(rc);
    return nullptr;
  }
  return list;
}
}  // namespace

Socket listen_tcp(const Endpoint& e) {
  std::string why;
  addrinfo* list = resolve(e, true, &why);
  if (list == nullptr) throw InputError(e.text(), why);
  Socket s;
  for (addrinfo* a = list; a != nullptr && !s.valid(); a = a->ai_next) {
    Socket c(socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol));
    if (!c.valid()) continue;
    const int one = 1;
    setsockopt(c.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (bind(c.fd(), a->ai_addr, a->ai_addrlen) == 0 && listen(c.fd(), 8) == 0) {
      configure(c.fd());
      s = std::move(c);
    } else {
      why = std::strerror(errno);
    }
  }
  freeaddrinfo(list);
  if (!s.valid()) throw InputError(e.text(), "cannot listen: " + why);
  return s;
}

uint16_t local_port(const Socket& s) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  if (getsockname(s.fd(), reinterpret_cast<sockaddr*>(&a), &n) != 0) return 0;
  if (a.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&a)->sin_port);
  return ntohs(reinterpret_cast<sockaddr_in6*>(&a)->sin6_port);
}

Socket accept_tcp(const Socket& listener, std::string* peer) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  Socket s(accept4(listener.fd(), reinterpret_cast<sockaddr*>(&a), &n, SOCK_CLOEXEC));
  if (!s.valid()) return s;
  configure(s.fd());
  char host[INET6_ADDRSTRLEN] = "?";
  uint16_t port = 0;
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<sockaddr_in*>(&a);
    inet_ntop(AF_INET, &v4->sin_addr, host, sizeof host);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<sockaddr_in6*>(&a);
    inet_ntop(AF_INET6, &v6->sin6_addr, host, sizeof host);
    port = ntohs(v6->sin6_port);
  }
  if (peer != nullptr) *peer = std::string(host) + ":" + std::to_string(port);
  return s;
}

Socket connect_tcp(const Endpoint& e, int timeout_ms, std::string* why) {
  addrinfo* list = resolve(e, false, why);
  if (list == nullptr) return Socket();
  Socket s;
  for (addrinfo* a = list; a != nullptr && !s.valid(); a = a->ai_next) {
    Socket c(socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol));
    if (!c.valid()) continue;
    configure(c.fd());
    int rc = connect(c.fd(), a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      pollfd p{c.fd(), POLLOUT, 0};
      rc = poll(&p, 1, timeout_ms) == 1 ? 0 : -1;
      int err = rc == 0 ? 0 : ETIMEDOUT;
      socklen_t len = sizeof err;
      if (rc == 0) getsockopt(c.fd(), SOL_SOCKET, SO_ERROR, &err, &len);
      errno = err;
      rc = err == 0 ? 0 : -1;
    }
    if (rc == 0)
      s = std::move(c);
    else
      *why = "cannot connect to " + e.text() + ": " + std::strerror(errno);
  }
  freeaddrinfo(list);
  return s;
}

void set_send_buffer(const Socket& s, int bytes) {
  setsockopt(s.fd(), SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
}

IoResult read_some(const Socket& s, std::span<uint8_t> into) {
  if (into.empty()) return {Io::ok, 0, 0};
  const ssize_t n = recv(s.fd(), into.data(), into.size(), 0);
  if (n > 0) return {Io::ok, size_t(n), 0};
  if (n == 0) return {Io::closed, 0, 0};
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return {Io::would_block, 0, 0};
  return {Io::error, 0, errno};
}

IoResult write_some(const Socket& s, std::span<const uint8_t> from) {
  if (from.empty()) return {Io::ok, 0, 0};
  const ssize_t n = send(s.fd(), from.data(), from.size(), MSG_NOSIGNAL);
  if (n >= 0) return {Io::ok, size_t(n), 0};
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return {Io::would_block, 0, 0};
  if (errno == EPIPE || errno == ECONNRESET) return {Io::closed, 0, errno};
  return {Io::error, 0, errno};
}

Wakeup::Wakeup() : fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}

void Wakeup::signal() const {
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = write(fd_.fd(), &one, sizeof one);
}

void Wakeup::drain() const {
  uint64_t v;
  [[maybe_unused]] const ssize_t n = read(fd_.fd(), &v, sizeof v);
}

}  // namespace vista::net
