// Renders a frame: adaptive ray sampling shared among a worker pool by one of two schemes,
// then resampling to the full-resolution image.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/image.h"
#include "core/rt/worker_pool.h"
#include "render/adaptive_sampling.h"
#include "render/lines.h"
#include "render/ray_caster.h"
#include "render/resampling.h"
#include "render/sample_lattice.h"

namespace vista {

enum class WorkScheme : uint8_t {
  scan_lines,  // rows of the lattice, level by level, first come first served
  regions,     // square regions with replicated edges, most expensive (last frame) first
};

struct FrameSettings {
  AdaptiveSettings sampling;
  WorkScheme scheme = WorkScheme::regions;
  ResamplingFilter filter = ResamplingFilter::bilinear;

  // One ray through every pixel: the reference the adaptive frames are measured against.
  static FrameSettings every_pixel() {
    FrameSettings s;
    s.sampling.start_spacing = s.sampling.final_spacing = 1;
    return s;
  }
};

// What the last frame cost, for benchmarks and the load-balance test mode (Fig. 16).
struct FrameStats {
  int64_t rays = 0;                    // rays cast, replicated edge rays included
  std::vector<double> worker_seconds;  // time each worker spent casting
  std::vector<int64_t> worker_rays;
  // Regions scheme: which worker rendered each region (row-major), for Fig. 15.
  int regions_x = 0, regions_y = 0, region_size = 0;
  std::vector<int> region_worker;
  // Costliest first: each worker takes its own rows' regions in this order, then the others'
  // from the cheap end.
  std::vector<int> region_order;
  std::vector<double> region_seconds;  // what each region cost this frame (row-major)
  RayCounters counters;                // with counting on (FrameRenderer::set_counting), else zero
};

// The image of a frame and the samples behind it.
struct Frame {
  SampleLattice lattice;
  ColorImage image;
  int spacing = 1;  // the lattice spacing the image was resampled from
  std::vector<glm::vec4> scratch;
  RgbImage display;      // the last resolved image (render_image), reused
  LineDepth line_depth;  // line drawing's scratch, reused
  // How the lattice was sampled (its start spacing is the lattice's own), so that
  // FrameRenderer::refine knows it may continue it.
  WorkScheme scheme = WorkScheme::regions;
  float threshold = 0.0f;
  Subdivision subdivision = Subdivision::partial;
  int completed_rows = 0;  // lattice rows FrameRenderer::complete has cast every point of
};

class FrameRenderer {
 public:
  explicit FrameRenderer(int threads = 0, int region_size = 64);
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  // Renders at the camera's size. Allocates only when the image or region grid grows, so a
  // steady sequence of frames allocates nothing. Throws InputError on bad settings.
  void render(const RenderScene& scene, const Camera& camera, const FrameSettings& settings,
              Frame& frame);
  // Progressive refinement of the frame last rendered into `frame`, from the same scene and
  // camera with the same start spacing: keeps its samples and casts only the finer levels
  // down to settings' final spacing. The result is bit-identical to render() with the same
  // settings. Falls back to render() when `frame` cannot be refined (another size, start
  // spacing, or already as fine).
  void refine(const RenderScene& scene, const Camera& camera, const FrameSettings& settings,
              Frame& frame);

  // Completes a frame refined to spacing 1 (from the same scene and camera, unchanged since)
  // into render()'s every-pixel frame, bit for bit:
  // casts the points refinement filled in from their neighbours (never the sampled ones again),
  // `rows` lattice rows a call, so a still session shows the picture sharpen and stays ready
  // to move between calls. Returns true once every row is done. A frame that is not at
  // spacing 1 for this camera's size is rendered every pixel at once instead.
  bool complete(const RenderScene& scene, const Camera& camera, const FrameSettings& settings,
                Frame& frame, int rows);

  // The frame's image over the background as 8-bit RGB, shared among the workers. `out` is
  // resized only when the size changes.
  void resolve(const Frame& frame, const glm::vec3& background, RgbImage& out);
  // Over a background image of the frame's size (video see-through).
  void resolve(const Frame& frame, const RgbImage& background, RgbImage& out);

  int threads() const { return pool_.threads(); }
  // The workers, idle between frames: work that must precede the next frame (the masks an
  // edit outdates) runs on them rather than on threads of its own.
  WorkerPool& pool() { return pool_; }
  int region_size() const { return region_size_; }
  const FrameStats& stats() const { return stats_; }
  // Counts what every ray costs into stats().counters (vista bench --stats); frames that are
  // timed leave it off, so the casting they time has no counting in it.
  void set_counting(bool on) { counting_ = on; }
  // Off: every ray takes the ray caster's general walk (RayCaster::set_specialised).
  void set_specialised(bool on) { caster_.set_specialised(on); }
  // Regions scheme: the most expensive of the previous frame first (the default, so the
  // cheap ones fill in at the end), or in index order (for measuring what that gains).
  void set_costliest_first(bool on) { costliest_first_ = on; }
  const RayCaster& caster() const { return caster_; }

 private:
  class CameraSource;
  struct WorkerScratch {
    std::vector<PixelResult> far_column, far_row;
    std::vector<VisibilityKnots> far_column_knots, far_row_knots;
    std::vector<PointState> far_column_state, far_row_state;
  };
  void render_frame(const RenderScene& scene, const Camera& camera, const FrameSettings& settings,
                    Frame& frame, int resume_spacing);
  // Around the casting of render_frame and complete: the frame's caster set-up (its shading
  // table built by the workers) and counters reset, then the counts collected.
  void begin_casting(const RenderScene& scene, const Camera& camera, bool few_rays);
  void end_casting();
  // The frame's image from its lattice at the frame's spacing, among the workers.
  void resample_image(Frame& frame, ResamplingFilter filter);
  void render_regions(Frame& frame, const AdaptiveSettings& sampling, const SampleSource& source,
                      int resume_spacing);
  void render_scan_lines(Frame& frame, const AdaptiveSettings& sampling, const SampleSource& source,
                         int resume_spacing);

  WorkerPool pool_;
  int region_size_;
  RayCaster caster_;
  FrameStats stats_;
  std::vector<WorkerScratch> scratch_;
  // Regions cut among the workers by the rows each one's part of the set-up covers: worker
  // p's in own_regions_ [own_first_[p], own_end_[p]), costliest first, still to take in
  // own_next_[p].
  struct alignas(64) OwnRange {
    std::atomic<uint64_t> range{0};
  };
  static int take_region(std::atomic<uint64_t>& range, bool front);
  std::vector<int> own_regions_, own_first_, own_end_;
  std::unique_ptr<OwnRange[]> own_next_;
  std::vector<int> region_order_;
  std::vector<double> region_seconds_;  // each region's cost in the previous frame
  std::atomic<int> next_{0};
  std::atomic<int64_t> rays_{0};
  bool counting_ = false;
  bool costliest_first_ = true;
  SharedRayCounters counters_;
};

}  // namespace vista
