// The renderer's dose-link thread: connect (and reconnect), HELLO, assemble revisions from
// slabs, publish complete ones through the triple buffer, forward beam edits.
#include "firmware-host/dose_link/dose_link_client.h"
#include "core/monotonic_clock.h"
#include "firmware-host/dose_link/keep_connected.h"

#include <poll.h>

#include <chrono>
#include <cmath>
#include <cstring>

namespace vista {
namespace {

bool same_grid(const GridGeometry& a, const GridGeometry& b) {
  // The wire carries float32 geometry: compare to well under a micrometre of it.
  const double tol = 1e-3;
  if (a.dims != b.dims) return false;
  for (int c = 0; c < 3; ++c) {
    if (std::abs(a.spacing[c] - b.spacing[c]) > tol || std::abs(a.origin[c] - b.origin[c]) > tol)
      return false;
    for (int r = 0; r < 3; ++r)
      if (std::abs(a.direction[c][r] - b.direction[c][r]) > 1e-5) return false;
  }
  return true;
}

constexpr size_t kOutCapacity = 8192;  // a HELLO or one VISTA_BEAM with a full MLC
static_assert(igtl::message_size(2, igtl::kMaxBeamEditSize) <= kOutCapacity);

}  // namespace

DoseLinkClient::DoseLinkClient(DoseLinkSettings settings)
    : settings_(std::move(settings)), reader_(settings_.receive_capacity), out_(kOutCapacity) {}

DoseLinkClient::~DoseLinkClient() {
  stop();
}

void DoseLinkClient::log(const std::string& m) const {
  if (settings_.log) settings_.log(m);
}

void DoseLinkClient::start() {
  link_.start([this] { run(); });
}

void DoseLinkClient::stop() {
  link_.stop();
}

const DoseRevision* DoseLinkClient::latest() {
  if (buffers_.acquire()) front_ = &buffers_.front();
  return front_ != nullptr && front_->volume ? front_ : nullptr;
}

bool DoseLinkClient::send_edit(const igtl::BeamEdit& e) {
  staged_.id = e.edit_id;
  staged_.size = uint16_t(igtl::beam_edit_content_size(e.beam));
  igtl::encode_beam_edit(e, std::span<uint8_t>(staged_.bytes).first(staged_.size));
  if (!edits_.push(staged_)) return false;
  link_.wake().signal();
  return true;
}

bool DoseLinkClient::wait_for_revisions(uint64_t count, int timeout_ms) {
  std::unique_lock<std::mutex> lock(wait_mutex_);
  return published_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                             [&] { return stats_.revisions.load() >= count; });
}

void DoseLinkClient::run() {
  keep_connected(settings_.engine, {settings_.connect_timeout_ms, settings_.reconnect_ms},
                 link_.flag(), link_.wake(), settings_.log, [this](net::Socket& s) {
                   ++stats_.connects;
                   stats_.connected = true;
                   log("connected to the dose engine at " + settings_.engine.text());
                   session(s);
                   stats_.connected = false;
                   if (begun_ || slices_seen_ > 0) ++stats_.incomplete_revisions;
                   begun_ = false;  // the last complete revision stays published
                   slices_seen_ = 0;
                   std::fill(slice_seen_.begin(), slice_seen_.end(), 0);
                   reader_.reset();
                 });
}

void DoseLinkClient::session(net::Socket& s) {
  size_t out_size = 0, out_sent = 0;
  out_size = igtl::write_status_message(out_, settings_.version, "vista-render", igtl::kStatusOk, 0,
                                        "HELLO",
                                        std::string("voxel=") + igtl::voxel_name(settings_.voxel));
  while (link_.running()) {
    if (out_sent == out_size) {
      out_size = out_sent = 0;
      if (edits_.pop(&sending_)) {
        const size_t n = igtl::message_size(settings_.version, sending_.size);
        const std::span<uint8_t> m(out_.data(), n);
        std::copy_n(sending_.bytes.begin(), sending_.size,
                    m.begin() + std::ptrdiff_t(igtl::content_offset(settings_.version)));
        igtl::seal_message(m, settings_.version, "VISTA_BEAM", "vista-render", 0, sending_.id);
        out_size = n;
        ++stats_.edits_sent;
      }
    }
    pollfd fds[2] = {{s.fd(), short(POLLIN | (out_sent < out_size ? POLLOUT : 0)), 0},
                     {link_.wake().fd(), POLLIN, 0}};
    poll(fds, 2, 100);
    if (fds[1].revents & POLLIN) link_.wake().drain();
    if (out_sent < out_size) {
      const net::IoResult w =
          net::write_some(s, std::span<const uint8_t>(out_.data() + out_sent, out_size - out_sent));
      if (w.status == net::Io::closed || w.status == net::Io::error) {
        log("dose engine connection lost while sending");
        ++stats_.dropped_connections;
        return;
      }
      if (w.status == net::Io::ok) out_sent += w.bytes;
    }
    if (fds[0].revents & (POLLERR | POLLNVAL)) {
      log("dose engine connection failed");
      ++stats_.dropped_connections;
      return;
    }
    if (!(fds[0].revents & (POLLIN | POLLHUP))) continue;
    while (true) {
      const net::IoResult r = net::read_some(s, reader_.free_space());
      if (r.status == net::Io::would_block) break;
      if (r.status != net::Io::ok) {
        log(r.status == net::Io::closed ? "the dose engine closed the connection"
                                        : std::string("read failed: ") + std::strerror(r.error));
        ++stats_.dropped_connections;
        return;
      }
      stats_.bytes += r.bytes;
      reader_.commit(r.bytes);
      igtl::Message m;
      igtl::Status st;
      while ((st = reader_.next(&m)) == igtl::Status::ok)
        if (!handle(m)) {
          ++stats_.dropped_connections;
          return;
        }
      if (st != igtl::Status::truncated) {
        ++stats_.bad_messages;
        ++stats_.dropped_connections;
        log(std::string("dropping the dose link: ") + igtl::describe(st) +
            "; the last complete dose stays shown");
        return;
      }
    }
  }
}

bool DoseLinkClient::handle(const igtl::Message& m) {
  if (m.is("IMAGE")) return on_slab(m);
  if (m.is("STATUS")) {
    igtl::StatusBody s;
    if (igtl::decode_status(m.content, &s) != igtl::Status::ok) {
      ++stats_.bad_messages;
      log("STATUS shorter than its fixed part; ignored");
      return true;
    }
    const std::string_view name = s.name_text();
    if (name == "DOSE_BEGIN") {
      igtl::RevisionInfo r;
      if (!igtl::parse_revision(s.text, &r)) {
        ++stats_.bad_messages;
        log("DOSE_BEGIN text does not parse: '" + std::string(s.text) + "'; revision ignored");
        begun_ = false;
        return true;
      }
      if (begun_ || slices_seen_ > 0) ++stats_.incomplete_revisions;
      assembling_ = r;
      begun_ = true;
      slices_seen_ = 0;
      std::fill(slice_seen_.begin(), slice_seen_.end(), 0);
    } else if (name == "DOSE_END") {
      igtl::RevisionInfo r;
      if (igtl::parse_revision(s.text, &r)) stats_.last_compute_ms = r.compute_ms;
    } else if (s.code != igtl::kStatusOk) {
      ++stats_.edits_refused_by_engine;
      log("dose engine reports: " + std::string(s.text));
    }
    return true;
  }
  ++stats_.ignored_messages;
  return true;
}

void DoseLinkClient::carry_forward(const DoseRevision& shown) {
  // Only reads `shown`, which the render thread may be reading too; writes only the back slot.
  DoseRevision& next = buffers_.back();
  const GridGeometry& g = shown.volume->geometry();
  if (!next.volume || !same_grid(next.volume->geometry(), g))
    next.volume = std::make_unique<RenderVolume>(*shown.volume);
  else
    next.volume->copy_voxels_from(*shown.volume);
}

bool DoseLinkClient::on_slab(const igtl::Message& m) {
  igtl::DoseSlab slab;
  const igtl::Status st = igtl::decode_dose_slab(m.content, &slab);
  GridGeometry grid;
  if (st != igtl::Status::ok || !igtl::slab_grid(slab.image, &grid)) {
    ++stats_.bad_messages;
    log(std::string("IMAGE refused: ") +
        (st != igtl::Status::ok ? igtl::describe(st) : "grid axes zero or not finite"));
    return true;  // framing is intact: the next message can still be trusted
  }
  const uint32_t id = m.extended.message_id;
  if (m.header.version >= 2 && begun_ && id != assembling_.revision) {
    ++stats_.stale_slabs;
    return true;
  }
  if (!begun_) {
    // A peer without DOSE_BEGIN (any OpenIGTLink sender): its slabs form revisions as they
    // cover the grid; the message ID (version 2) says which.
    if (m.header.version >= 2 && id != assembling_.revision) {
      assembling_ = {};
      assembling_.revision = id;
      slices_seen_ = 0;
      std::fill(slice_seen_.begin(), slice_seen_.end(), 0);
    }
    assembling_.voxel = igtl::DoseVoxel(slab.image.scalar_type);
  }
  DoseRevision& back = buffers_.back();
  if (!back.volume || !same_grid(back.volume->geometry(), grid)) {
    back.volume =
        std::make_unique<RenderVolume>(grid, std::vector<float>(size_t(grid.voxel_count()), 0.0f));
  }
  if (slice_seen_.size() != size_t(grid.dims.z)) {
    slice_seen_.assign(size_t(grid.dims.z), 0);
    slices_seen_ = 0;
  }
  // Into a slice-sized staging copy of the volume's own voxels, then through write_slices so
  // the bricks that read these slices are refreshed now, not at publication.
  const int k0 = slab.image.subvolume_offset[2], nk = slab.image.subvolume_size[2];
  const size_t plane = size_t(grid.dims.x) * size_t(grid.dims.y);
  staging_.resize(plane * size_t(nk));
  if (slab.image.subvolume_size[0] != grid.dims.x || slab.image.subvolume_size[1] != grid.dims.y)
    back.volume->read_slices(k0, nk, staging_.data());
  igtl::DoseSlab local = slab;
  local.image.subvolume_offset[2] = 0;
  local.image.size[2] = uint16_t(nk);
  stats_.nonfinite_voxels += igtl::copy_slab_voxels(local, assembling_.scale, staging_.data());
  back.volume->write_slices(k0, nk, staging_.data());
  ++stats_.slabs;
  for (int k = k0; k < k0 + nk; ++k)
    if (!slice_seen_[size_t(k)]) slice_seen_[size_t(k)] = 1, ++slices_seen_;
  if (slices_seen_ == grid.dims.z) {
    // A version 1 peer without DOSE_BEGIN numbers nothing: count its revisions here.
    if (!begun_ && m.header.version < 2) assembling_.revision = stats_.revision.load() + 1;
    back.info = assembling_;
    back.received_ns = monotonic_ns();
    back.partial = false;
    back.slices_received = grid.dims.z;
    back.publication = ++publications_;
    stats_.edits_included.store(std::max(stats_.edits_included.load(), back.info.edits));
    const DoseRevision& shown = back;
    buffers_.publish();
    if (settings_.publish_partial) carry_forward(shown);
    {
      std::lock_guard<std::mutex> lock(wait_mutex_);
      stats_.revision = assembling_.revision;
      ++stats_.revisions;
    }
    published_.notify_all();
    begun_ = false;
    slices_seen_ = 0;
    std::fill(slice_seen_.begin(), slice_seen_.end(), 0);
  } else if (settings_.publish_partial && monotonic_ns() - last_partial_ns_ >=
                                              int64_t(settings_.partial_interval_ms) * 1'000'000) {
    last_partial_ns_ = monotonic_ns();
    back.info = assembling_;
    back.received_ns = last_partial_ns_;
    back.partial = true;
    back.slices_received = slices_seen_;
    back.publication = ++publications_;
    const DoseRevision& shown = back;
    buffers_.publish();
    ++stats_.partial_publications;
    carry_forward(shown);
  }
  return true;
}

}  // namespace vista
