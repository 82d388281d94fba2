// Frames whose ImageToReference cannot be formed (an INVALID tool) are not sent with an
// embedded pose, and INVALID transforms are not sent, as PlusServer does with
// SendValidTransformsOnly; the receiver never sees what the tracker did not see.
#include "firmware-host/recon/plus_replay_server.h"

#include <poll.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "io/niu/igtl_image.h"
#include "io/niu/igtl_messages.h"
#include "io/niu/igtl_transform.h"
#include "recon/calibration_chain.h"

namespace vista {

PlusReplayServer::PlusReplayServer(const UltrasoundSetup& setup, PlusReplaySettings settings)
    : setup_(setup), settings_(std::move(settings)) {
  if (!setup_.sequence) throw InputError(setup_.description.where, "a replay needs a recording");
  if (!(settings_.speed > 0)) throw InputError("replay", "speed must be > 0");
  listener_ = net::listen_tcp(settings_.listen);
  port_ = net::local_port(listener_);
  const size_t pixels = size_t(setup_.sequence->width) * size_t(setup_.sequence->height);
  message_.resize(igtl::message_size(settings_.version, igtl::kImageHeaderSize + pixels));
}

PlusReplayServer::~PlusReplayServer() {
  stop();
}

void PlusReplayServer::start() {
  thread_.start([this] { run(); });
}

void PlusReplayServer::stop() {
  thread_.stop();
}

bool PlusReplayServer::send_all(net::Socket& c, std::span<const uint8_t> bytes) {
  while (!bytes.empty() && thread_.running()) {
    const net::IoResult w = net::write_some(c, bytes);
    if (w.status == net::Io::closed || w.status == net::Io::error) return false;
    if (w.status == net::Io::ok) {
      bytes = bytes.subspan(w.bytes);
      continue;
    }
    pollfd fds[2] = {{c.fd(), POLLOUT, 0}, {thread_.wake().fd(), POLLIN, 0}};
    poll(fds, 2, 100);
  }
  return bytes.empty();
}

bool PlusReplayServer::play(net::Socket& c) {
  const PlusSequence& seq = *setup_.sequence;
  const UltrasoundDescription& d = setup_.description;
  const int w = seq.width, h = seq.height;
  const glm::dmat4 mf = recon::mf_from_stored(seq.image_orientation, w, h);
  const uint16_t v = settings_.version;
  const int64_t t0 = monotonic_ns();
  const double first = seq.frames.front().timestamp_s;
  for (size_t k = 0; k < seq.frames.size() && thread_.running(); ++k) {
    const PlusFrame& f = seq.frames[k];
    const int64_t due = t0 + int64_t((f.timestamp_s - first) / settings_.speed * 1e9);
    for (int64_t now = monotonic_ns(); now < due && thread_.running(); now = monotonic_ns()) {
      pollfd p{thread_.wake().fd(), POLLIN, 0};
      poll(&p, 1, int(std::min<int64_t>((due - now) / 1'000'000 + 1, 100)));
    }
    if (!f.image_valid) continue;
    const auto probe = f.transforms.find(d.probe_tool);
    const auto reference = f.transforms.find(d.reference_tool);
    const bool probe_ok = probe != f.transforms.end() && probe->second.valid;
    const bool reference_ok = reference != f.transforms.end() && reference->second.valid;
    const uint64_t stamp = igtl::timestamp_from_seconds(f.timestamp_s);
    glm::dmat4 T_reference_pixel(1.0);
    if (settings_.embedded_pose) {
      if (!probe_ok || !reference_ok) continue;
      // The calibration is of MF pixels, which are what is sent.
      T_reference_pixel = recon::image_to_reference(reference->second.matrix, probe->second.matrix,
                                                    setup_.image_to_probe);
    }
    igtl::ImageHeader ih;
    ih.scalar_type = 3;
    ih.endian = 2;
    ih.coordinate = 1;  // libOpenIGTLink's default, which PLUS leaves (its frames are not RAS)
    ih.size = ih.subvolume_size = {uint16_t(w), uint16_t(h), 1};
    igtl::set_image_to_frame(&ih, T_reference_pixel);
    const std::span<uint8_t> content(message_.data() + igtl::content_offset(v),
                                     igtl::kImageHeaderSize + size_t(w) * size_t(h));
    igtl::encode_image_header(ih, content.first<igtl::kImageHeaderSize>());
    // PLUS sends MF pixels: the stored image mirrored as its orientation says.
    const std::span<const uint8_t> src = seq.frame_pixels(k);
    uint8_t* out = content.data() + igtl::kImageHeaderSize;
    const bool mirror_x = mf[0][0] < 0.0, mirror_y = mf[1][1] < 0.0;
    for (int y = 0; y < h; ++y) {
      const uint8_t* row = src.data() + size_t(mirror_y ? h - 1 - y : y) * size_t(w);
      uint8_t* to = out + size_t(y) * size_t(w);
      if (mirror_x)
        std::reverse_copy(row, row + w, to);
      else
        std::copy(row, row + w, to);
    }
    igtl::seal_message(message_, v, "IMAGE", settings_.image_device, stamp, 0);
    if (!send_all(c, message_)) return false;
    if (!settings_.embedded_pose) {
      for (const auto& [name, ok, it] : {std::tuple{d.probe_tool, probe_ok, probe},
                                         std::tuple{d.reference_tool, reference_ok, reference}}) {
        if (!ok) continue;
        std::array<uint8_t, igtl::message_size(1, igtl::kTransformContentSize) + 12> t{};
        const std::span<uint8_t> m(t.data(), igtl::message_size(v, igtl::kTransformContentSize));
        igtl::encode_transform(
            it->second.matrix,
            m.subspan(igtl::content_offset(v)).first<igtl::kTransformContentSize>());
        igtl::seal_message(m, v, "TRANSFORM", name, stamp, 0);
        if (!send_all(c, m)) return false;
      }
    }
    frames_sent_.fetch_add(1);
  }
  sweep_done_ = true;
  return true;
}

void PlusReplayServer::run() {
  auto log = [this](const std::string& m) {
    if (settings_.log) settings_.log(m);
  };
  while (thread_.running()) {
    pollfd fds[2] = {{listener_.fd(), POLLIN, 0}, {thread_.wake().fd(), POLLIN, 0}};
    poll(fds, 2, 100);
    if (fds[1].revents & POLLIN) thread_.wake().drain();
    std::string peer;
    net::Socket c = net::accept_tcp(listener_, &peer);
    if (!c.valid()) continue;
    clients_.fetch_add(1);
    log("client " + peer + ": playing " + std::to_string(setup_.sequence->frames.size()) +
        " frames");
    bool connected = true;
    do connected = play(c);
    while (connected && settings_.loop && thread_.running());
    // The sweep is over: hold the connection, as a PlusServer whose source has stopped does,
    // until the client leaves.
    std::array<uint8_t, 4096> sink;
    while (connected && thread_.running()) {
      pollfd p[2] = {{c.fd(), POLLIN, 0}, {thread_.wake().fd(), POLLIN, 0}};
      poll(p, 2, 100);
      if (p[1].revents & POLLIN) thread_.wake().drain();
      const net::IoResult r = net::read_some(c, sink);
      connected = r.status == net::Io::ok || r.status == net::Io::would_block;
    }
    // Stopping: no one may connect between this client's close and the server's end.
    if (!thread_.running()) listener_ = net::Socket();
    log("client " + peer + " left");
  }
}

}  // namespace vista
