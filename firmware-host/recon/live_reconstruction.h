// The session's reconstruction thread: takes each captured ultrasound frame, the probe's (and
// reference's) pose interpolated at the frame's time plus the temporal offset, pastes it,
// fills holes around what changed, and publishes a new volume generation for the renderer
// through a triple buffer, copying only the bricks that changed since that buffer's last
// generation. After start-up it allocates nothing, locks nothing and never blocks.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "core/rt/pose_history.h"
#include "core/rt/triple_buffer.h"
#include "firmware-host/recon/ultrasound_frames.h"
#include "firmware-host/recon/ultrasound_setup.h"
#include "recon/frame_mask.h"
#include "recon/hole_filler.h"
#include "recon/slice_paster.h"

namespace vista {

// What the renderer takes: the volume (patient space) and where the newest frame was.
struct UltrasoundGeneration {
  RenderVolume volume;
  uint64_t publication = 0;         // 0: nothing published into this buffer yet
  uint64_t frames = 0;              // frames pasted into it
  glm::dmat4 T_patient_pixel{1.0};  // the newest frame's pixels in patient space
  glm::ivec2 frame_size{0};         // its width and height (0: no frame yet)
  int64_t frame_ns = 0;             // its capture time
};

struct LiveReconstructionStats {
  std::atomic<uint64_t> frames{0}, pasted{0}, no_pose{0}, pose_gap{0}, pose_invalid{0},
      wrong_format{0}, publications{0}, bricks_copied{0};
  std::atomic<int64_t> last_frame_to_publication_ns{0};
};

class LiveReconstruction {
 public:
  // Allocates the grid, the hole filler and three render volumes. `reference` may be null
  // (the tracker is the reference frame); neither history is read for frames that carry their
  // own pose. `hook` is called on the thread when its start-up is
  // over (steady) and as it stops, as the session's other real-time threads do.
  LiveReconstruction(const UltrasoundSetup& setup, UltrasoundFrameSource& frames,
                     const rt::PoseHistory& probe, const rt::PoseHistory* reference,
                     std::function<void(const char*, bool)> hook = {}, bool quiet = false);
  ~LiveReconstruction();
  void start();
  void stop();

  // Render thread: the newest generation, or null before the first. Allocation-free.
  const UltrasoundGeneration* latest();
  const LiveReconstructionStats& stats() const { return stats_; }
  // Nothing held, queued or unpublished: every frame taken so far is in the latest generation.
  // Read the frame count first: a frame counted is never missed by a later idle().
  bool idle() const { return idle_.load(std::memory_order_seq_cst); }
  const GridGeometry& patient_grid() const { return patient_grid_; }

 private:
  void run();
  int64_t pose_time(const UltrasoundFrame& f) const;  // its capture time plus the offset
  bool pose_due(const UltrasoundFrame& f) const;
  bool paste(const UltrasoundFrame& f);
  void publish(int64_t now_ns);

  UltrasoundSetup setup_;
  UltrasoundFrameSource& frames_;
  const rt::PoseHistory& probe_;
  const rt::PoseHistory* reference_;
  std::function<void(const char*, bool)> hook_;
  bool quiet_;
  GridGeometry patient_grid_;
  recon::ReconstructionVolume volume_;
  std::optional<recon::HoleFiller> filler_;
  recon::FrameMask mask_;  // built for the first frame's size
  glm::dmat4 flip_{1.0};
  rt::TripleBuffer<UltrasoundGeneration> buffers_;
  bool have_front_ = false;
  std::vector<uint64_t> changed_at_;  // per brick: the publication that last changed it
  std::vector<uint32_t> copy_;        // scratch: the bricks one publication copies
  uint64_t published_generation_ = 0, publication_ = 0;
  bool filled_since_publish_ = false;
  glm::dmat4 newest_T_{1.0};
  glm::ivec2 newest_size_{0};
  int64_t newest_ns_ = 0, oldest_unpublished_ns_ = 0;
  LiveReconstructionStats stats_;
  std::atomic<bool> running_{false}, idle_{false};
  std::thread thread_;
};

}  // namespace vista
