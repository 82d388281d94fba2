// vista-dosed's network loop and compute thread. Each peer gets only the newest revision: a
// slow peer skips revisions instead of queueing them, so memory stays one message per peer.
#include "firmware-host/dose_link/dose_server.h"
#include "core/monotonic_clock.h"

#include <poll.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "io/niu/dose_slab.h"
#include "io/niu/igtl_messages.h"
#include "io/niu/igtl_stream.h"

namespace vista {
namespace {

// OpenIGTLink timestamps: seconds since 1970 above, a binary fraction below.
uint64_t igtl_timestamp() {
  const auto t = std::chrono::system_clock::now().time_since_epoch();
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(t);
  const double frac = std::chrono::duration<double>(t - s).count();
  return (uint64_t(s.count()) << 32) | uint64_t(frac * 4294967296.0);
}

constexpr const char* kDevice = "vista-dosed";

struct Snapshot {
  uint32_t revision = 0;
  GridGeometry grid;  // the full dose grid, or the coarse one of a coarse-first pass
  bool coarse = false;
  std::vector<float> dose;
  float max_dose = 0;
  uint32_t edits = 0;
  double compute_ms = 0;
  int64_t computed_ns = 0;
};

struct Peer {
  net::Socket socket;
  std::string name;
  igtl::MessageReader reader;
  bool hello = false;
  uint16_t version = 2;
  igtl::DoseVoxel voxel = igtl::DoseVoxel::f32;
  std::shared_ptr<const Snapshot> sending;
  float scale = 1.0f;
  int next_slice = 0;
  bool end_sent = true;
  std::vector<uint8_t> out;
  size_t out_size = 0, out_sent = 0;
  int64_t last_progress_ns = 0;
  int64_t partial_since_ns = 0;  // when a message began arriving and has not been completed
  std::string notice;            // a STATUS to send before the next dose message
  bool warned_unknown = false;

  explicit Peer(size_t capacity) : reader(capacity) {}
};

}  // namespace

LinkLog stderr_log(std::string prefix) {
  return [prefix = std::move(prefix)](const std::string& m) {
    std::fprintf(stderr, "%s: %s\n", prefix.c_str(), m.c_str());
  };
}

struct DoseServer::Impl {
  std::unique_ptr<DoseEngine> engine;
  std::unique_ptr<DoseEngine> coarse;  // coarse-first passes, when given
  DoseServerSettings settings;
  DoseServerStats stats;
  net::Socket listener;
  net::Wakeup wake;
  std::vector<std::unique_ptr<Peer>> peers;
  std::thread io_thread, compute_thread;
  std::atomic<bool> running{false};

  std::mutex mutex;  // engine-side state shared by the two threads (not a real-time process)
  std::condition_variable edits_ready;
  std::map<uint16_t, igtl::BeamEdit> pending;
  std::shared_ptr<const Snapshot> latest;
  uint32_t revision = 0;

  void log(const std::string& m) const {
    if (settings.log) settings.log(m);
  }

  void publish(const DoseEngine& from, bool coarse_pass, uint32_t edits, double ms) {
    auto s = std::make_shared<Snapshot>();
    s->grid = from.grid();
    s->coarse = coarse_pass;
    s->dose = from.total();
    for (float v : s->dose) s->max_dose = std::max(s->max_dose, v);
    s->edits = edits;
    s->compute_ms = ms;
    s->computed_ns = monotonic_ns();
    {
      std::lock_guard<std::mutex> lock(mutex);
      s->revision = ++revision;
      latest = s;
    }
    stats.revision = s->revision;
    wake.signal();
  }

  void compute_loop() {
    while (true) {
      std::map<uint16_t, igtl::BeamEdit> edits;
      {
        std::unique_lock<std::mutex> lock(mutex);
        edits_ready.wait(lock, [&] { return !running || !pending.empty(); });
        if (!running) return;
        edits.swap(pending);  // edits that arrived meanwhile are coalesced: newest per beam
      }
      uint32_t newest = 0;
      for (auto& [index, e] : edits) {
        e.beam.name = engine->beam(index).name;
        newest = std::max(newest, e.edit_id);
      }
      // Coarse first when asked: a quick look on a grid of twice the spacing, then the full.
      for (DoseEngine* pass : {coarse.get(), engine.get()}) {
        if (pass == nullptr) continue;
        const auto t0 = std::chrono::steady_clock::now();
        for (const auto& [index, e] : edits) pass->edit_beam(index, e.beam);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        publish(*pass, pass == coarse.get(), newest, ms);
        log("revision " + std::to_string(stats.revision.load()) +
            (pass == coarse.get() ? " (coarse)" : "") + ": " + std::to_string(edits.size()) +
            " beam edit(s) up to #" + std::to_string(newest) + ", " +
            std::to_string(int(ms + 0.5)) + " ms");
      }
      stats.edits_applied += edits.size();
    }
  }

  // Lays one message into the peer's buffer: content written by `fill` at its offset.
  template <typename Fill>
  void compose(Peer& p, std::string_view type, uint32_t id, size_t content, Fill fill) {
    const size_t total = igtl::message_size(p.version, content);
    if (p.out.size() < total) p.out.resize(total);
    const std::span<uint8_t> m(p.out.data(), total);
    fill(m.subspan(igtl::content_offset(p.version)));
    igtl::seal_message(m, p.version, type, kDevice, igtl_timestamp(), id);
    p.out_size = total;
    p.out_sent = 0;
  }

  void compose_status(Peer& p, uint16_t code, int64_t subcode, std::string_view name,
                      const std::string& text, uint32_t id) {
    compose(p, "STATUS", id, igtl::status_content_size(text),
            [&](std::span<uint8_t> c) { igtl::encode_status(code, subcode, name, text, c); });
  }

  igtl::RevisionInfo info(const Peer& p) const {
    igtl::RevisionInfo r;
    r.revision = p.sending->revision;
    r.voxel = p.voxel;
    r.scale = p.scale;
    r.slices = p.sending->grid.dims.z;
    r.coarse = p.sending->coarse;
    r.edits = p.sending->edits;
    r.compute_ms = p.sending->compute_ms;
    r.computed_ns = p.sending->computed_ns;
    return r;
  }

  // The next message for an idle peer: a notice, a new revision's start, a slab, its end.
  void next_message(Peer& p) {
    if (!p.notice.empty()) {
      compose_status(p, igtl::kStatusConfigurationError, 0, "ERROR", p.notice, 0);
      p.notice.clear();
      return;
    }
    if (!p.hello) return;
    std::shared_ptr<const Snapshot> now;
    {
      std::lock_guard<std::mutex> lock(mutex);
      now = latest;
    }
    if (now && now != p.sending) {
      if (p.sending && !p.end_sent) ++stats.revisions_abandoned;
      p.sending = now;
      p.scale = igtl::voxel_scale(p.voxel, now->max_dose);
      p.next_slice = 0;
      p.end_sent = false;
      compose_status(p, igtl::kStatusOk, now->revision, "DOSE_BEGIN",
                     igtl::format_revision(info(p)), now->revision);
      return;
    }
    if (!p.sending || p.end_sent) return;
    const GridGeometry& g = p.sending->grid;
    if (p.next_slice < g.dims.z) {
      const int k0 = p.next_slice, n = std::min(settings.slab_slices, g.dims.z - k0);
      compose(p, "IMAGE", p.sending->revision, igtl::dose_slab_content_size(g, n, p.voxel),
              [&](std::span<uint8_t> c) {
                igtl::encode_dose_slab(g, p.sending->dose.data(), k0, n, p.voxel, p.scale, c);
              });
      p.next_slice += n;
      return;
    }
    compose_status(p, igtl::kStatusOk, p.sending->revision, "DOSE_END",
                   igtl::format_revision(info(p)), p.sending->revision);
    p.end_sent = true;
    ++stats.revisions_sent;
  }

  // False when the peer must be dropped (reason logged).
  bool handle(Peer& p, const igtl::Message& m) {
    if (m.is("STATUS")) {
      igtl::StatusBody s;
      if (igtl::decode_status(m.content, &s) != igtl::Status::ok) {
        ++stats.bad_messages;
        log(p.name + ": STATUS body shorter than 30 bytes; ignored");
        return true;
      }
      if (s.name_text() == "HELLO") {
        igtl::RevisionInfo wanted;
        if (!igtl::parse_revision(s.text, &wanted)) {
          p.notice = "HELLO text '" + std::string(s.text) + "' does not parse; sending f32";
          wanted.voxel = igtl::DoseVoxel::f32;
        }
        p.hello = true;
        p.version = m.header.version;
        p.voxel = wanted.voxel;
        p.sending.reset();  // a hello (re)starts the stream with the newest revision
        log(p.name + ": hello, OpenIGTLink version " + std::to_string(p.version) + ", " +
            igtl::voxel_name(p.voxel) + " voxels");
      } else if (s.code != igtl::kStatusOk) {
        log(p.name + ": peer reports status " + std::to_string(s.code) + " " +
            std::string(s.name_text()) + ": " + std::string(s.text));
      }
      return true;
    }
    if (m.is("VISTA_BEAM")) {
      igtl::BeamEdit e;
      const igtl::Status st = igtl::decode_beam_edit(m.content, &e);
      std::string why;
      if (st != igtl::Status::ok)
        why = std::string("VISTA_BEAM refused: ") + igtl::describe(st);
      else if (e.beam_index >= engine->beams())
        why = "VISTA_BEAM refused: no beam " + std::to_string(e.beam_index) + " (the plan has " +
              std::to_string(engine->beams()) + ")";
      else if (const std::string no = engine->cannot_compute(e.beam); !no.empty())
        why = "VISTA_BEAM refused: " + no;
      if (!why.empty()) {
        ++stats.edits_refused;
        log(p.name + ": " + why);
        p.notice = why;
        return true;
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        pending[e.beam_index] = e;
      }
      edits_ready.notify_one();
      return true;
    }
    if (!p.warned_unknown) {
      log(p.name + ": ignoring message type '" + std::string(m.header.type_name()) + "'");
      p.warned_unknown = true;
    }
    return true;
  }

  bool read_from(Peer& p) {
    while (true) {
      const auto space = p.reader.free_space();
      const net::IoResult r = net::read_some(p.socket, space);
      if (r.status == net::Io::closed) {
        log(p.name + ": disconnected");
        return false;
      }
      if (r.status == net::Io::error) {
        log(p.name + ": read failed: " + std::strerror(r.error));
        return false;
      }
      if (r.status == net::Io::would_block) return true;
      p.reader.commit(r.bytes);
      igtl::Message m;
      igtl::Status s;
      while ((s = p.reader.next(&m)) == igtl::Status::ok)
        if (!handle(p, m)) return false;
      if (s != igtl::Status::truncated) {
        ++stats.bad_messages;
        log(p.name + ": dropping the connection: " + igtl::describe(s));
        return false;
      }
    }
  }

  // A slow writer: part of a message has sat unfinished for the stall timeout.
  bool stalled_mid_message(Peer& p, int64_t t) {
    if (p.reader.buffered() == 0) {
      p.partial_since_ns = 0;
      return false;
    }
    if (p.partial_since_ns == 0) p.partial_since_ns = t;
    if (t - p.partial_since_ns <= int64_t(settings.stall_timeout_ms) * 1000000) return false;
    ++stats.bad_messages;
    log(p.name + ": " + std::to_string(p.reader.buffered()) +
        " bytes of a message unfinished for " + std::to_string(settings.stall_timeout_ms) +
        " ms; dropping it");
    return true;
  }

  bool write_to(Peer& p, int64_t t) {
    while (true) {
      if (p.out_sent == p.out_size) {
        p.out_size = p.out_sent = 0;
        next_message(p);
        if (p.out_size == 0) {
          p.last_progress_ns = t;
          return true;
        }
        ++stats.messages_sent;
      }
      const net::IoResult r = net::write_some(
          p.socket, std::span<const uint8_t>(p.out.data() + p.out_sent, p.out_size - p.out_sent));
      if (r.status == net::Io::closed || r.status == net::Io::error) {
        log(p.name + ": write failed: " + (r.error ? std::strerror(r.error) : "closed"));
        return false;
      }
      if (r.status == net::Io::would_block) {
        if (t - p.last_progress_ns > int64_t(settings.stall_timeout_ms) * 1000000) {
          log(p.name + ": took nothing for " + std::to_string(settings.stall_timeout_ms) +
              " ms; dropping it");
          return false;
        }
        return true;
      }
      p.out_sent += r.bytes;
      stats.bytes_sent += r.bytes;
      p.last_progress_ns = t;
    }
  }

  void io_loop() {
    std::vector<pollfd> fds;
    while (running) {
      fds.clear();
      fds.push_back({listener.fd(), POLLIN, 0});
      fds.push_back({wake.fd(), POLLIN, 0});
      for (const auto& p : peers) {
        const bool busy = p->out_sent < p->out_size || !p->notice.empty() ||
                          (p->hello && (!p->end_sent || p->sending != latest_unlocked()));
        fds.push_back({p->socket.fd(), short(POLLIN | (busy ? POLLOUT : 0)), 0});
      }
      poll(fds.data(), nfds_t(fds.size()), 100);
      if (fds[1].revents & POLLIN) wake.drain();
      const int64_t t = monotonic_ns();
      if (fds[0].revents & POLLIN) accept_peers(t);
      for (size_t k = 0; k < peers.size();) {
        Peer& p = *peers[k];
        const short ev = k + 2 < fds.size() ? fds[k + 2].revents : 0;
        bool keep = !(ev & (POLLERR | POLLNVAL));
        if (keep && (ev & (POLLIN | POLLHUP))) keep = read_from(p);
        if (keep) keep = !stalled_mid_message(p, t);
        if (keep) keep = write_to(p, t);
        if (!keep) {
          ++stats.clients_dropped;
          peers.erase(peers.begin() + std::ptrdiff_t(k));
          fds.erase(fds.begin() + std::ptrdiff_t(k + 2));
          continue;
        }
        ++k;
      }
    }
  }

  std::shared_ptr<const Snapshot> latest_unlocked() {
    std::lock_guard<std::mutex> lock(mutex);
    return latest;
  }

  void accept_peers(int64_t t) {
    std::string name;
    for (net::Socket s; (s = net::accept_tcp(listener, &name)).valid();) {
      if (int(peers.size()) >= settings.max_clients) {
        ++stats.clients_refused;
        log(name + ": refused, already serving " + std::to_string(peers.size()) + " peers");
        continue;
      }
      auto p = std::make_unique<Peer>(settings.receive_capacity);
      p->socket = std::move(s);
      net::set_send_buffer(p->socket, settings.send_buffer_bytes);
      p->name = name;
      p->last_progress_ns = t;
      ++stats.clients_accepted;
      log(name + ": connected");
      peers.push_back(std::move(p));
    }
  }
};

DoseServer::DoseServer(std::unique_ptr<DoseEngine> engine, const std::vector<Beam>& beams,
                       DoseServerSettings settings, std::unique_ptr<DoseEngine> coarse)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (!net::is_loopback(settings.listen) && !settings.allow_remote)
    throw InputError(settings.listen.text(),
                     "refusing to listen beyond loopback unless asked explicitly");
  const GridGeometry& g = engine->grid();
  if (g.dims.x > 65535 || g.dims.y > 65535 || g.dims.z > 65535)
    throw InputError("dose grid", "OpenIGTLink IMAGE sizes are 16-bit; the grid is larger");
  settings.slab_slices = std::clamp(settings.slab_slices, 1, g.dims.z);
  m.settings = std::move(settings);
  m.engine = std::move(engine);
  m.coarse = std::move(coarse);
  m.listener = net::listen_tcp(m.settings.listen);
  if (m.coarse) m.coarse->set_beams(beams);
  const auto t0 = std::chrono::steady_clock::now();
  m.engine->set_beams(beams);
  m.publish(
      *m.engine, false, 0,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

DoseServer::~DoseServer() {
  stop();
}

uint16_t DoseServer::port() const {
  return net::local_port(impl_->listener);
}
const GridGeometry& DoseServer::grid() const {
  return impl_->engine->grid();
}
const DoseServerStats& DoseServer::stats() const {
  return impl_->stats;
}

void DoseServer::start() {
  Impl& m = *impl_;
  if (m.running.exchange(true)) return;
  m.compute_thread = std::thread([&m] { m.compute_loop(); });
  m.io_thread = std::thread([&m] { m.io_loop(); });
}

void DoseServer::stop() {
  Impl& m = *impl_;
  if (!m.running.exchange(false)) return;
  { std::lock_guard<std::mutex> lock(m.mutex); }  // the compute thread is waiting or will see it
  m.edits_ready.notify_all();
  m.wake.signal();
  m.io_thread.join();
  m.compute_thread.join();
}

}  // namespace vista
