// What casting a frame cost, counted per ray as it goes: `vista bench --stats` prints these so
// each change to the caster shows what work it removed.
#pragma once

#include <atomic>
#include <cstdint>

namespace vista {

struct RayCounters {
  int64_t rays = 0;            // rays cast
  int64_t rays_entering = 0;   // rays that met a grid's box at all
  int64_t bricks_tested = 0;   // bricks tested for skipping as rays reached them (all grids)
  int64_t bricks_skipped = 0;  // of those, jumped over without reading a voxel
  int64_t segments = 0;        // traversal steps: one cell, or one skipped brick, of any grid
  int64_t cells_loaded = 0;    // cells whose eight corners were read
  int64_t cubics_solved = 0;   // root findings on a cell's cubic (one per surface and cell)
  int64_t hits = 0;            // surfaces and polygons composited (opacity > 0)
  int64_t translucent = 0;     // of those, with opacity < 1
  int64_t dvr_pieces = 0;      // DVR pieces composited (emission-absorption integrals)

  template <class F>
  static void for_each_field(F&& f) {
    f("rays", &RayCounters::rays);
    f("entering", &RayCounters::rays_entering);
    f("bricks tested", &RayCounters::bricks_tested);
    f("bricks skipped", &RayCounters::bricks_skipped);
    f("segments", &RayCounters::segments);
    f("cells loaded", &RayCounters::cells_loaded);
    f("cubics solved", &RayCounters::cubics_solved);
    f("hits", &RayCounters::hits);
    f("translucent", &RayCounters::translucent);
    f("DVR pieces", &RayCounters::dvr_pieces);
  }
  void add(const RayCounters& o) {
    for_each_field([&](const char*, int64_t RayCounters::*m) { this->*m += o.*m; });
  }
};

// The same, added to by many workers at once (statistics runs only: an atomic add per field
// and ray is no cost worth avoiding there, and no frame that is timed counts).
struct SharedRayCounters {
  std::atomic<int64_t> value[10] = {};
  void add(const RayCounters& c) {
    int i = 0;
    RayCounters::for_each_field([&](const char*, int64_t RayCounters::*m) {
      value[i++].fetch_add(c.*m, std::memory_order_relaxed);
    });
  }
  RayCounters load() const {
    RayCounters c;
    int i = 0;
    RayCounters::for_each_field(
        [&](const char*, int64_t RayCounters::*m) { c.*m = value[i++].load(); });
    return c;
  }
  void clear() {
    for (auto& v : value) v.store(0);
  }
};

}  // namespace vista
