// The sender's timestamps are mapped onto our clock by one offset per connection, taken at the
// first message: a PlusServer stamps an IMAGE and the TRANSFORMs of the same tracked frame
// alike, and one fixed offset keeps them matching exactly (a drifting estimate would not).
#include "firmware-host/recon/plus_server_client.h"

#include <poll.h>

#include <cstring>

#include "core/monotonic_clock.h"
#include "firmware-host/dose_link/keep_connected.h"
#include "io/niu/igtl_image.h"
#include "io/niu/igtl_transform.h"
#include "recon/calibration_chain.h"

namespace vista {
namespace {
const char* const kReadFailed = "read from the PlusServer failed";
const char* const kBadStream = "dropping the PlusServer connection";
}  // namespace

PlusServerClient::PlusServerClient(PlusServerSettings settings, rt::PoseHistory* probe,
                                   rt::PoseHistory* reference)
    : settings_(std::move(settings)),
      probe_(probe),
      reference_(reference),
      reader_(settings_.max_frame_bytes + 4096) {
  for (uint32_t k = 0; k < kSlots; ++k) {
    slots_[k].pixels.resize(settings_.max_frame_bytes);
    free_[free_count_++] = k;
  }
}

PlusServerClient::~PlusServerClient() {
  stop();
}

void PlusServerClient::log(const std::string& m) const {
  if (settings_.log) settings_.log(m);
}

void PlusServerClient::start() {
  link_.start([this] { run(); });
}

void PlusServerClient::stop() {
  link_.stop();
}

bool PlusServerClient::next(UltrasoundFrame* f) {
  uint32_t k;
  if (!ready_.pop(&k)) return false;
  *f = slots_[k].frame;
  return true;
}

void PlusServerClient::release(const UltrasoundFrame& f) {
  returned_.push(f.token);  // never full: it holds more than there are slots
}

int64_t PlusServerClient::local_ns(uint64_t t, int64_t received_ns) {
  if (t == 0) return received_ns;  // the sender did not stamp it
  const int64_t remote = igtl::timestamp_ns(t);
  if (!have_offset_) {
    offset_ns_ = received_ns - remote;
    have_offset_ = true;
  }
  return remote + offset_ns_;
}

void PlusServerClient::handle(const igtl::Message& m) {
  const int64_t now = monotonic_ns();
  if (m.is("IMAGE")) {
    if (!settings_.image_device.empty() && m.header.device() != settings_.image_device) {
      stats_.ignored_messages.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    igtl::GreyFrame g;
    if (igtl::decode_grey_frame(m.content, &g) != igtl::Status::ok) {
      stats_.wrong_format.fetch_add(1, std::memory_order_relaxed);  // reported as the link ends
      return;
    }
    if (g.pixels.size() > settings_.max_frame_bytes) {
      stats_.too_large.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    // Counted before the slot check so that frames() includes those dropped, as a grabber's does.
    stats_.images.fetch_add(1, std::memory_order_relaxed);
    uint32_t k;
    while (returned_.pop(&k)) free_[free_count_++] = k;
    if (free_count_ == 0) {
      stats_.dropped_full.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    k = free_[--free_count_];
    Slot& s = slots_[k];
    std::memcpy(s.pixels.data(), g.pixels.data(), g.pixels.size());
    UltrasoundFrame& f = s.frame;
    f.pixels = std::span<const uint8_t>(s.pixels.data(), g.pixels.size());
    f.width = g.width();
    f.height = g.height();
    f.bytes_per_line = size_t(f.width);
    f.grey8 = true;
    f.t_ns = local_ns(m.header.timestamp, now);
    f.has_pose = settings_.embedded_pose;
    f.T_reference_pixel = settings_.embedded_pose ? igtl::image_to_frame(g.image) : glm::dmat4(1.0);
    f.token = k;
    ready_.push(k);
    if (!steady_ && settings_.hook) {
      settings_.hook("plus server", true);  // start-up is over once a frame has come through
      steady_ = true;
    }
    return;
  }
  if (m.is("TRANSFORM") && !settings_.embedded_pose) {
    rt::PoseHistory* h = m.header.device() == settings_.probe_transform ? probe_
                         : !settings_.reference_transform.empty() &&
                                 m.header.device() == settings_.reference_transform
                             ? reference_
                             : nullptr;
    if (h == nullptr) {
      stats_.ignored_messages.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    glm::dmat4 matrix;
    TimedPose p;
    if (igtl::decode_transform(m.content, &matrix) != igtl::Status::ok ||
        !recon::rigid_pose_from_matrix(matrix, &p.pose)) {
      stats_.bad_messages.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    p.t_ns = local_ns(m.header.timestamp, now);
    stats_.transforms.fetch_add(1, std::memory_order_relaxed);
    if (!h->push(p)) stats_.poses_rejected.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  stats_.ignored_messages.fetch_add(1, std::memory_order_relaxed);  // STATUS, other tools, ...
}

void PlusServerClient::run() {
  keep_connected(
      settings_.server, {settings_.connect_timeout_ms, settings_.reconnect_ms}, link_.flag(),
      link_.wake(), settings_.log, [this](net::Socket& s) {
        stats_.connects.fetch_add(1);
        stats_.connected = true;
        log("connected to the PlusServer at " + settings_.server.text());
        const uint64_t wrong_before = stats_.wrong_format.load();
        const char* why = session(s);
        if (steady_ && settings_.hook) settings_.hook("plus server", false);
        steady_ = false;
        stats_.connected = false;
        reader_.reset();
        have_offset_ = false;  // a restarted server may have another clock
        if (const uint64_t n = stats_.wrong_format.load() - wrong_before)
          log(std::to_string(n) + " IMAGE messages skipped: not one slice of 8-bit grey pixels");
        if (why == kReadFailed)
          log(std::string(why) + ": " + std::strerror(end_errno_));
        else if (why == kBadStream)
          log(std::string(why) + ": " + igtl::describe(end_status_) + "; the volume so far stays");
        else if (why)
          log(why);
      });
}

// Says why the connection ended (null when stopped) without building text: the caller logs
// it once the thread is no longer steady.
const char* PlusServerClient::session(net::Socket& s) {
  while (link_.running()) {
    pollfd fds[2] = {{s.fd(), POLLIN, 0}, {link_.wake().fd(), POLLIN, 0}};
    poll(fds, 2, 100);
    if (fds[1].revents & POLLIN) link_.wake().drain();
    if (fds[0].revents & (POLLERR | POLLNVAL)) {
      stats_.dropped_connections.fetch_add(1);
      return "PlusServer connection failed";
    }
    if (!(fds[0].revents & (POLLIN | POLLHUP))) continue;
    while (true) {
      const net::IoResult r = net::read_some(s, reader_.free_space());
      if (r.status == net::Io::would_block) break;
      if (r.status != net::Io::ok) {
        stats_.dropped_connections.fetch_add(1);
        end_errno_ = r.error;
        return r.status == net::Io::closed ? "the PlusServer closed the connection" : kReadFailed;
      }
      reader_.commit(r.bytes);
      igtl::Message m;
      igtl::Status st;
      while ((st = reader_.next(&m)) == igtl::Status::ok) handle(m);
      if (st != igtl::Status::truncated) {
        stats_.bad_messages.fetch_add(1);
        stats_.dropped_connections.fetch_add(1);
        end_status_ = st;
        return kBadStream;
      }
    }
  }
  return nullptr;
}

}  // namespace vista
