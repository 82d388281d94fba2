// The engine side of the NIU dose link (`vista-dosed`): serves each revision of the dose as
// OpenIGTLink IMAGE slabs framed by DOSE_BEGIN / DOSE_END, applies VISTA_BEAM edits.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/niu/tcp_socket.h"
#include "sim/dose/dose_engine.h"

namespace vista {

using LinkLog = std::function<void(const std::string&)>;
// Writes "prefix: message" lines to stderr.
LinkLog stderr_log(std::string prefix);

struct DoseServerSettings {
  net::Endpoint listen;       // loopback:18944 unless asked otherwise
  bool allow_remote = false;  // a non-loopback address is refused unless this is set
  int slab_slices = 1;        // slices per IMAGE message
  int max_clients = 4;
  int stall_timeout_ms = 10000;       // a peer that takes nothing for this long is dropped
  size_t receive_capacity = 1 << 16;  // largest message accepted from a peer
  int send_buffer_bytes = 1 << 20;    // kernel send buffer per peer
  LinkLog log;
};

struct DoseServerStats {
  std::atomic<uint32_t> revision{0};  // newest computed
  std::atomic<uint64_t> clients_accepted{0}, clients_dropped{0}, clients_refused{0};
  std::atomic<uint64_t> edits_applied{0}, edits_refused{0}, revisions_sent{0},
      revisions_abandoned{0}, messages_sent{0}, bytes_sent{0}, bad_messages{0};
};

class DoseServer {
 public:
  // Listens at once (throws InputError when it cannot) and computes revision 1 of `beams`.
  // With `coarse` (an engine on a coarser grid over the same patient), every edit is first
  // published as a coarse revision, then as the full one.
  DoseServer(std::unique_ptr<DoseEngine> engine, const std::vector<Beam>& beams,
             DoseServerSettings settings, std::unique_ptr<DoseEngine> coarse = nullptr);
  ~DoseServer();
  DoseServer(const DoseServer&) = delete;
  DoseServer& operator=(const DoseServer&) = delete;

  uint16_t port() const;
  const GridGeometry& grid() const;
  void start();  // the network and compute threads
  void stop();
  const DoseServerStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vista
