// Work distribution of adaptive sampling: scan lines level by level, or cost-ordered regions.
#include "render/frame_renderer.h"

#include <algorithm>
#include <string>

#include "core/error.h"
#include "render/resolve.h"

namespace vista {

class FrameRenderer::CameraSource final : public SampleSource {
 public:
  CameraSource(const RayCaster& caster, const Camera& camera, SharedRayCounters* counters)
      : caster_(caster), camera_(camera), counters_(counters) {}
  RayResult sample(int x, int y) const override {
    const Ray ray = camera_.ray(x + 0.5, y + 0.5);
    if (!counters_) return caster_.cast(ray);
    RayCounters c;
    const RayResult px = caster_.cast(ray, c);
    counters_->add(c);
    return px;
  }
  void sample_row(int x0, int y, int step, int n, PixelResult* out, VisibilityKnots* knots,
                  int stride) const override {
    if (!counters_) return caster_.cast_row(x0, y, step, n, out, knots, stride);
    RayCounters c;
    caster_.cast_row(x0, y, step, n, out, knots, stride, c);
    counters_->add(c);
  }

 private:
  const RayCaster& caster_;
  const Camera& camera_;
  SharedRayCounters* counters_;
};

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// The part of `rows` lattice rows, split among `parts` as the set-up and the resampling split
// them (slice_of), that holds the middle of region row `ry` of `size` rows.
int owner_of(int ry, int size, int rows, int parts) {
  return part_holding(std::min(rows - 1, ry * size + size / 2), rows, parts);
}

// A worker's regions still to take, [first, end) of own_regions_, in one word so that its owner
// (from the front) and the others (from the back) take each exactly once without a lock.
uint64_t pack_range(int first, int end) {
  return uint64_t(uint32_t(first)) | uint64_t(uint32_t(end)) << 32;
}
}  // namespace

int FrameRenderer::take_region(std::atomic<uint64_t>& range, bool front) {
  uint64_t v = range.load(std::memory_order_relaxed);
  for (;;) {
    const int first = int(uint32_t(v)), end = int(v >> 32);
    if (first >= end) return -1;
    const uint64_t next = front ? pack_range(first + 1, end) : pack_range(first, end - 1);
    if (range.compare_exchange_weak(v, next, std::memory_order_relaxed))
      return front ? first : end - 1;
  }
}

FrameRenderer::FrameRenderer(int threads, int region_size)
    : pool_(threads), region_size_(region_size), scratch_(size_t(pool_.threads())) {
  if (region_size < 1 || (region_size & (region_size - 1)) != 0)
    throw InputError("frame renderer", "region size must be a power of two (got " +
                                           std::to_string(region_size) + ")");
  for (WorkerScratch& s : scratch_) {
    s.far_column.resize(size_t(region_size) + 1);
    s.far_row.resize(size_t(region_size) + 1);
    s.far_column_knots.resize(size_t(region_size) + 1);
    s.far_row_knots.resize(size_t(region_size) + 1);
    s.far_column_state.resize(size_t(region_size) + 1);
    s.far_row_state.resize(size_t(region_size) + 1);
  }
  stats_.worker_seconds.assign(size_t(pool_.threads()), 0.0);
  stats_.worker_rays.assign(size_t(pool_.threads()), 0);
  own_first_.assign(size_t(pool_.threads()), 0);
  own_end_.assign(size_t(pool_.threads()), 0);
  own_next_ = std::make_unique<OwnRange[]>(size_t(pool_.threads()));
}

void FrameRenderer::render(const RenderScene& scene, const Camera& camera,
                           const FrameSettings& settings, Frame& frame) {
  render_frame(scene, camera, settings, frame, 0);
}

void FrameRenderer::refine(const RenderScene& scene, const Camera& camera,
                           const FrameSettings& settings, Frame& frame) {
  const AdaptiveSettings& a = settings.sampling;
  const bool can = frame.lattice.image_width() == camera.width &&
                   frame.lattice.image_height() == camera.height &&
                   frame.lattice.start_spacing() == a.start_spacing &&
                   frame.spacing > a.final_spacing && frame.spacing <= a.start_spacing &&
                   frame.scheme == settings.scheme && frame.threshold == a.threshold &&
                   frame.subdivision == a.subdivision;
  render_frame(scene, camera, settings, frame, can ? frame.spacing : 0);
}

bool FrameRenderer::complete(const RenderScene& scene, const Camera& camera,
                             const FrameSettings& settings, Frame& frame, int rows) {
  SampleLattice& lattice = frame.lattice;
  if (frame.spacing != 1 || lattice.image_width() != camera.width ||
      lattice.image_height() != camera.height) {
    FrameSettings all = settings;
    all.sampling.start_spacing = all.sampling.final_spacing = 1;
    render_frame(scene, camera, all, frame, 0);
    frame.completed_rows = lattice.points_y();
    return true;
  }
  const int y0 = frame.completed_rows, y1 = std::min(lattice.points_y(), y0 + std::max(1, rows));
  if (y0 >= y1) return true;
  begin_casting(scene, camera, false);
  const CameraSource source(caster_, camera, counting_ ? &counters_ : nullptr);
  next_.store(y0);
  auto job = [&](int worker) {
    const auto t0 = std::chrono::steady_clock::now();
    int64_t rays = 0;
    for (;;) {
      const int y = next_.fetch_add(1);
      if (y >= y1) break;
      for (int x = 0; x < lattice.points_x(); ++x) {
        if (lattice.state(x, y) != PointState::filled) continue;
        store_ray(source.sample(x, y), &lattice.at(x, y), &lattice.knots(x, y));
        lattice.state(x, y) = PointState::sampled;
        ++rays;
      }
    }
    stats_.worker_seconds[size_t(worker)] += seconds_since(t0);
    stats_.worker_rays[size_t(worker)] += rays;
    rays_.fetch_add(rays, std::memory_order_relaxed);
  };
  pool_.run(job);
  end_casting();
  // The whole image again, not only the new rows: callers draw over it (lines) each frame.
  resample_image(frame, settings.filter);
  frame.completed_rows = y1;
  return y1 >= lattice.points_y();
}

void FrameRenderer::render_frame(const RenderScene& scene, const Camera& camera,
                                 const FrameSettings& settings, Frame& frame, int resume_spacing) {
  const AdaptiveSettings& sampling = settings.sampling;
  validate_adaptive_settings(sampling);
  if (settings.scheme == WorkScheme::regions && sampling.start_spacing > region_size_)
    throw InputError("frame renderer", "start spacing " + std::to_string(sampling.start_spacing) +
                                           " is larger than the " + std::to_string(region_size_) +
                                           "-pixel regions");
  // Frames that stop at a spacing of 4 or more cast at most a sixteenth of the pixels.
  begin_casting(scene, camera, sampling.final_spacing >= 4);
  frame.lattice.reset(camera.width, camera.height, sampling.start_spacing);
  // The resampling scratch for the finest spacing that needs it, so that no later frame of
  // this size allocates.
  const size_t scratch = size_t(camera.width) * size_t((frame.lattice.points_y() - 1) / 2 + 1);
  if (frame.scratch.size() < scratch) frame.scratch.resize(scratch);
  frame.image.resize(camera.width, camera.height);
  const CameraSource source(caster_, camera, counting_ ? &counters_ : nullptr);
  if (settings.scheme == WorkScheme::regions)
    render_regions(frame, sampling, source, resume_spacing);
  else
    render_scan_lines(frame, sampling, source, resume_spacing);
  end_casting();
  frame.spacing = sampling.final_spacing;
  frame.completed_rows = sampling.start_spacing == 1 ? frame.lattice.points_y() : 0;
  frame.scheme = settings.scheme;
  frame.threshold = sampling.threshold;
  frame.subdivision = sampling.subdivision;
  resample_image(frame, settings.filter);
}

void FrameRenderer::begin_casting(const RenderScene& scene, const Camera& camera, bool few_rays) {
  const bool table = caster_.begin_frame_deferred(scene, camera, few_rays);
  if (table || caster_.pixel_bounds_pending()) {
    const int parts = pool_.threads();
    auto build = [&](int worker) {
      if (table) caster_.build_table_part(worker, parts);
      caster_.build_pixel_bounds_part(worker, parts);
    };
    pool_.run(build);
  }
  std::fill(stats_.worker_seconds.begin(), stats_.worker_seconds.end(), 0.0);
  std::fill(stats_.worker_rays.begin(), stats_.worker_rays.end(), int64_t(0));
  rays_.store(0);
  if (counting_) counters_.clear();
}

void FrameRenderer::end_casting() {
  stats_.rays = rays_.load();
  if (counting_) stats_.counters = counters_.load();
}

void FrameRenderer::resample_image(Frame& frame, ResamplingFilter filter) {
  for (int pass = 0; pass < 2; ++pass) {
    const int parts = pool_.threads();
    auto job = [&](int worker) {
      resample_part(frame.lattice, frame.spacing, filter, frame.image, frame.scratch, pass, worker,
                    parts);
    };
    pool_.run(job);
  }
}

namespace {
template <class Background>
void resolve_shared(WorkerPool& pool, const Frame& frame, const Background& background,
                    RgbImage& out) {
  const ColorImage& img = frame.image;
  if (out.width != img.width || out.height != img.height) out = RgbImage(img.width, img.height);
  const int parts = pool.threads();
  auto job = [&](int worker) {
    const Slice rows = slice_of(img.height, worker, parts);
    resolve_rows(img, background, rows.begin, rows.end, out);
  };
  pool.run(job);
}
}  // namespace

void FrameRenderer::resolve(const Frame& frame, const glm::vec3& background, RgbImage& out) {
  resolve_shared(pool_, frame, background, out);
}

void FrameRenderer::resolve(const Frame& frame, const RgbImage& background, RgbImage& out) {
  resolve_shared(pool_, frame, background, out);
}

void FrameRenderer::render_regions(Frame& frame, const AdaptiveSettings& sampling,
                                   const SampleSource& source, int resume_spacing) {
  SampleLattice& lattice = frame.lattice;
  const int R = region_size_;
  const int last_x = lattice.points_x() - 1, last_y = lattice.points_y() - 1;
  const int nx = (last_x + R - 1) / R, ny = (last_y + R - 1) / R, n = nx * ny;
  if (stats_.regions_x != nx || stats_.regions_y != ny || stats_.region_size != R) {
    stats_.regions_x = nx;
    stats_.regions_y = ny;
    stats_.region_size = R;
    stats_.region_worker.assign(size_t(n), 0);
    region_seconds_.assign(size_t(n), 0.0);
    region_order_.resize(size_t(n));
    own_regions_.resize(size_t(n));
  }
  // Most expensive first, so the cheap regions fill in at the end (ties in index order).
  for (int i = 0; i < n; ++i) region_order_[size_t(i)] = i;
  if (costliest_first_)
    std::sort(region_order_.begin(), region_order_.end(), [&](int a, int b) {
      const double ca = region_seconds_[size_t(a)], cb = region_seconds_[size_t(b)];
      return ca != cb ? ca > cb : a < b;
    });
  stats_.region_order = region_order_;  // the same size each frame: no allocation
  // Each worker's own regions are those among the rows its part of the frame's set-up (the
  // per-pixel bounds) and of the resampling covers, so most of what it reads it wrote itself:
  // taken at random, half came from the other core's cache, and each worker cast its half 11 %
  // slower than one worker casts the whole. A worker takes its own regions costliest first,
  // then the others' cheapest first, so the frame still ends on cheap regions.
  const int parts = pool_.threads();
  const int rows = std::max(1, lattice.image_height());
  const bool every_pixel = sampling.start_spacing == 1;
  // A counting sort by worker, keeping the cost order: own_end_ counts each worker's regions,
  // then is the cursor its regions are filled at, which leaves it at their end.
  std::fill(own_end_.begin(), own_end_.end(), 0);
  for (int r = 0; r < n; ++r) ++own_end_[size_t(owner_of(r / nx, R, rows, parts))];
  for (int p = 0, at = 0; p < parts; ++p) {
    own_first_[size_t(p)] = at;
    at += own_end_[size_t(p)];
    own_end_[size_t(p)] = own_first_[size_t(p)];
  }
  for (const int r : region_order_)
    own_regions_[size_t(own_end_[size_t(owner_of(r / nx, R, rows, parts))]++)] = r;
  for (int p = 0; p < parts; ++p)
    own_next_[size_t(p)].range.store(pack_range(own_first_[size_t(p)], own_end_[size_t(p)]));
  auto job = [&](int worker) {
    WorkerScratch& s = scratch_[size_t(worker)];
    for (int victim = worker, tried = 0;;) {
      const int k = take_region(own_next_[size_t(victim)].range, victim == worker);
      if (k < 0) {
        if (++tried == parts) return;
        victim = (victim + 1) % parts;
        continue;
      }
      const int r = own_regions_[size_t(k)];
      const auto t0 = std::chrono::steady_clock::now();
      LatticeWindow w;
      w.lattice = &lattice;
      w.x0 = (r % nx) * R;
      w.y0 = (r / nx) * R;
      w.x1 = std::min(w.x0 + R, last_x);
      w.y1 = std::min(w.y0 + R, last_y);
      // Every pixel from the start: nothing is refined, so no window needs its neighbours' edge
      // points, and each ends where the next begins (replicated edges were 3 % of the rays).
      if (w.x1 < last_x) {
        if (every_pixel)
          w.x1 -= 1;
        else
          w.far_x = w.x1;
      }
      if (w.y1 < last_y) {
        if (every_pixel)
          w.y1 -= 1;
        else
          w.far_y = w.y1;
      }
      w.far_column = s.far_column.data();
      w.far_column_knots = s.far_column_knots.data();
      w.far_column_state = s.far_column_state.data();
      w.far_row = s.far_row.data();
      w.far_row_knots = s.far_row_knots.data();
      w.far_row_state = s.far_row_state.data();
      if (resume_spacing > 0) {
        // The far edges at the coarser levels were cast by the neighbours, which own them and
        // write only finer points this frame: copy them into the edge buffers.
        if (w.far_x != INT_MAX)
          for (int y = w.y0; y <= w.y1; y += resume_spacing) {
            w.far_column[y - w.y0] = lattice.at(w.x1, y);
            if (lattice.at(w.x1, y).knots_apart)
              w.far_column_knots[y - w.y0] = lattice.knots(w.x1, y);
            w.far_column_state[y - w.y0] = lattice.state(w.x1, y);
          }
        if (w.far_y != INT_MAX)
          for (int x = w.x0; x < w.x1 || (x == w.x1 && w.far_x == INT_MAX); x += resume_spacing) {
            w.far_row[x - w.x0] = lattice.at(x, w.y1);
            if (lattice.at(x, w.y1).knots_apart) w.far_row_knots[x - w.x0] = lattice.knots(x, w.y1);
            w.far_row_state[x - w.x0] = lattice.state(x, w.y1);
          }
      }
      const int64_t rays = sample_window(w, source, sampling, resume_spacing);
      const double dt = seconds_since(t0);
      region_seconds_[size_t(r)] = dt;
      stats_.region_worker[size_t(r)] = worker;
      stats_.worker_seconds[size_t(worker)] += dt;
      stats_.worker_rays[size_t(worker)] += rays;
      rays_.fetch_add(rays, std::memory_order_relaxed);
    }
  };
  pool_.run(job);
  stats_.region_seconds = region_seconds_;
}

void FrameRenderer::render_scan_lines(Frame& frame, const AdaptiveSettings& sampling,
                                      const SampleSource& source, int resume_spacing) {
  const LatticeWindow w = whole_lattice(frame.lattice);
  // One pass per level: a level reads only the coarser one, which the pass before finished.
  const int first = resume_spacing > 0 ? resume_spacing / 2 : sampling.start_spacing;
  for (int s = first; s >= sampling.final_spacing; s /= 2) {
    const bool start = resume_spacing <= 0 && s == sampling.start_spacing;
    const int rows = lattice_rows(w, s);
    const int spacing = s;
    next_.store(0);
    auto job = [&](int worker) {
      const auto t0 = std::chrono::steady_clock::now();
      int64_t rays = 0;
      // Each worker refines a private copy of the window descriptor: it holds no state.
      LatticeWindow mine = w;
      for (;;) {
        const int k = next_.fetch_add(1);
        if (k >= rows) break;
        rays += start ? sample_start_rows(mine, spacing, k, k + 1, source)
                      : refine_rows(mine, spacing * 2, k, k + 1, source, sampling);
      }
      stats_.worker_seconds[size_t(worker)] += seconds_since(t0);
      stats_.worker_rays[size_t(worker)] += rays;
      rays_.fetch_add(rays, std::memory_order_relaxed);
    };
    pool_.run(job);
  }
}

}  // namespace vista
