// The renderer side of the NIU dose link: a link thread receives dose slabs into a back
// buffer, refreshes its bricks slice by slice, and publishes only complete revisions; the
// render thread takes the newest with latest(), which never waits on the network.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/rt/spsc_ring.h"
#include "core/rt/triple_buffer.h"
#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/dose_link/keep_connected.h"
#include "io/niu/dose_slab.h"
#include "io/niu/igtl_messages.h"
#include "io/niu/igtl_stream.h"
#include "io/niu/tcp_socket.h"
#include "render/volume.h"

namespace vista {

struct DoseLinkSettings {
  net::Endpoint engine;
  uint16_t version = 2;                          // 1 for OpenIGTLink 1.x peers
  igtl::DoseVoxel voxel = igtl::DoseVoxel::f32;  // what to ask the engine for
  size_t receive_capacity = size_t(64) << 20;    // largest message accepted
  int connect_timeout_ms = 1000;
  int reconnect_ms = 250;
  // Publish revisions while their slices arrive too (at most every partial_interval_ms), each
  // the previous revision with the slices received so far; off: only complete revisions.
  bool publish_partial = false;
  int partial_interval_ms = 25;
  LinkLog log;
};

// One complete dose revision as published to the renderer.
struct DoseRevision {
  std::unique_ptr<RenderVolume> volume;  // reallocated only when the grid changes
  igtl::RevisionInfo info;               // from DOSE_BEGIN (revision, voxel type, scale)
  int64_t received_ns = 0;               // steady clock when its last slab arrived
  bool partial = false;                  // slices still to come (publish_partial)
  int slices_received = 0;               // of info.slices
  uint64_t publication = 0;              // counts every publication, partial ones included
};

struct DoseLinkStats {
  std::atomic<bool> connected{false};
  std::atomic<uint32_t> revision{0};        // newest published
  std::atomic<uint32_t> edits_included{0};  // the newest edit id in a published revision
  std::atomic<uint64_t> connects{0}, revisions{0}, slabs{0}, bytes{0}, dropped_connections{0},
      bad_messages{0}, ignored_messages{0}, stale_slabs{0}, incomplete_revisions{0},
      nonfinite_voxels{0}, edits_sent{0}, edits_refused_by_engine{0}, partial_publications{0};
  std::atomic<double> last_compute_ms{0.0};
};

class DoseLinkClient {
 public:
  explicit DoseLinkClient(DoseLinkSettings settings);
  ~DoseLinkClient();
  DoseLinkClient(const DoseLinkClient&) = delete;
  DoseLinkClient& operator=(const DoseLinkClient&) = delete;

  void start();
  void stop();

  // Render thread: the newest complete revision, or nullptr before the first. The revision
  // stays intact until the next call. Never allocates, locks or waits.
  const DoseRevision* latest();
  // Control thread: encodes a beam edit and queues its bytes for the engine (never allocates,
  // whatever the beam's name); false (counted) when the queue is full.
  bool send_edit(const igtl::BeamEdit& e);

  // For start-up and tests (blocks): until `count` revisions in all have been published.
  bool wait_for_revisions(uint64_t count, int timeout_ms);
  const DoseLinkStats& stats() const { return stats_; }

 private:
  void run();
  void session(net::Socket& socket);
  bool handle(const igtl::Message& m);
  bool on_slab(const igtl::Message& m);
  // After a publication: the new back slot made equal to the one just published, so the
  // revision goes on from what is shown (partial publication only).
  void carry_forward(const DoseRevision& shown);
  void log(const std::string& m) const;

  DoseLinkSettings settings_;
  DoseLinkStats stats_;
  rt::TripleBuffer<DoseRevision> buffers_;
  const DoseRevision* front_ = nullptr;
  // Encoded VISTA_BEAM content: plain bytes, so the ring's copies allocate nothing.
  struct EncodedEdit {
    uint32_t id = 0;
    uint16_t size = 0;
    std::array<uint8_t, igtl::kMaxBeamEditSize> bytes{};
  };
  rt::SpscRing<EncodedEdit, 64> edits_;
  EncodedEdit staged_;   // the control thread's encoding space (one producer)
  EncodedEdit sending_;  // the link thread's copy of the edit it is sending
  LinkThread link_;      // last: stopped before the rest is destroyed
  std::mutex wait_mutex_;
  std::condition_variable published_;

  // Link thread state for the revision being assembled.
  igtl::MessageReader reader_;
  igtl::RevisionInfo assembling_;
  bool begun_ = false;
  std::vector<uint8_t> slice_seen_;
  int slices_seen_ = 0;
  std::vector<uint8_t> out_;
  std::vector<float> staging_;  // one slab's voxels on their way into the back buffer
  uint64_t publications_ = 0;
  int64_t last_partial_ns_ = 0;
};

}  // namespace vista
