// Hole filling for freehand reconstructions: voxels no pixel reached take a value from the
// known voxels around them, by kernels tried in order (PLUS's HoleFillingElement list). It
// reads only known voxels, so a fill never feeds another and filling incrementally, brick by
// brick as frames arrive, gives what one pass over the finished volume would.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

#include "recon/slice_paster.h"

namespace vista::recon {

enum class HoleKernel : uint8_t {
  nearest,                // mean of the known voxels at the smallest distance in the cube
  gaussian,               // Gaussian-weighted mean of the known voxels in the cube
  gaussian_accumulation,  // the same, each voxel also weighted by its accumulated weight
  inverse_distance,       // 1/r-weighted mean of the known voxels in the cube
  stick,                  // linear between the two ends of the shortest known-to-known sticks
};
const char* hole_kernel_name(HoleKernel k);

struct HoleFillingStep {
  HoleKernel kernel = HoleKernel::gaussian;
  int size = 3;                  // cube edge in voxels (odd)
  double stdev = 1.0;            // Gaussian sigma in voxels
  double min_known_ratio = 0.0;  // at least this fraction of the cube must be known
  int stick_length = 9;          // longest stick in voxels
  int sticks = 1;                // how many of the shortest sticks are averaged
};

struct HoleCounts {
  uint64_t examined = 0;  // holes looked at
  uint64_t filled = 0;
};

class HoleFiller {
 public:
  // Precomputes every kernel's offsets and weights; allocates its scratch here.
  HoleFiller(const GridGeometry& grid, std::vector<HoleFillingStep> steps);
  // How far (voxels, Chebyshev) a fill reads: the bricks within it of a changed brick refill.
  int reach() const { return reach_; }
  // When set, every hole examined records there whether it was filled (1) or not (0): which
  // voxels hold a value at all, for measuring accuracy (a filled value may be 0).
  void record_filled(uint8_t* per_voxel) { filled_out_ = per_voxel; }

  // Fills every hole of the volume.
  HoleCounts fill_all(ReconstructionVolume& v);
  // Fills the holes in the bricks within reach of a brick stamped after `since` (a generation
  // from ReconstructionVolume::generation()). Allocates nothing.
  HoleCounts fill_changed(ReconstructionVolume& v, uint64_t since);
  // The same in pieces, for a thread that must keep up with frames: queue the bricks within
  // reach of those stamped after `since`, then fill at most `max_bricks` of the queue at a
  // time. Once the queue is empty the volume is as fill_all would leave it. Allocation-free.
  void queue_changed(const ReconstructionVolume& v, uint64_t since);
  HoleCounts fill_queued(ReconstructionVolume& v, size_t max_bricks);
  size_t queued() const { return queue_count_; }
  // The bricks the last fill_changed or fill_queued refilled (render BrickGrid indices): what
  // changed for the renderer besides the pasted bricks.
  std::span<const uint32_t> refilled_bricks() const { return refilled_; }

 private:
  struct Tap {
    int64_t offset;
    float weight;
    int distance2;  // squared voxel distance, for nearest
  };
  bool fill_voxel(const ReconstructionVolume& v, int i, int j, int k, float* out) const;
  HoleCounts fill_brick(ReconstructionVolume& v, int bx, int by, int bz);

  GridGeometry grid_;
  std::vector<HoleFillingStep> steps_;
  std::vector<std::vector<Tap>> taps_;  // per step (empty for stick)
  int reach_ = 0;
  glm::ivec3 bricks_{0};
  std::vector<uint8_t> mark_;    // per brick: queued for a refill
  std::vector<uint32_t> queue_;  // FIFO ring of queued bricks, one slot per brick
  size_t queue_head_ = 0, queue_count_ = 0;
  std::vector<uint32_t> refilled_;  // reserved for every brick
  uint8_t* filled_out_ = nullptr;
};

}  // namespace vista::recon
