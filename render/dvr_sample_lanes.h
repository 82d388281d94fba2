// The media of a ray's shown DVR steps, several at once in SIMD lanes, as dvr_sample gives them.
#pragma once

#include <cstdint>

#include "render/dvr_step_scan.h"
#include "render/normals.h"
#include "render/shading.h"
#include "render/transfer_function.h"
#include "render/volume.h"

namespace vista {

// What a DVR sample reads: the anatomy, its transfer function, and for shaded DVR the normals
// and this frame's shading table (normals null: unshaded).
struct DvrSampleSource {
  const RenderVolume* grid = nullptr;
  const TransferFunction* transfer = nullptr;
  const NormalVolume* normals = nullptr;
  const ShadingTable* table = nullptr;
};

inline constexpr int kDvrSampleBatch = 8;

// A shown DVR step waiting for its sample: step k of the ray, and the cell under its middle
// (clamped into the brick that held it, as the scan found it).
struct DvrQueuedStep {
  double k;
  int32_t cell[3];
};

// One batch's media: colour (lit where shaded and the extinction is positive) and extinction
// per mm, by sample.
struct DvrSampleBatch {
  float r[kDvrSampleBatch], g[kDvrSampleBatch], b[kDvrSampleBatch];
  float extinction[kDvrSampleBatch];
};

// The samples of steps[0, n) (n <= kDvrSampleBatch) of the ray `run` describes (its bricks'
// lo, hi and shown are not read), with the scalar walk's and dvr_sample's arithmetic operation
// for operation (no fused multiply-adds), so each equals dvr_sample's to the bit: many steps'
// trilinear blends, transfer lookups and shading in lanes instead of one latency chain after
// another. Steps are queued across bricks, since a brick shows only one or two.
void sample_dvr_steps(const DvrSampleSource& source, const DvrStepRun& run,
                      const DvrQueuedStep* steps, int n, DvrSampleBatch* out);

}  // namespace vista
