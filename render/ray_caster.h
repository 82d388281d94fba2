// Casts one ray through the scene: isosurfaces by exact root finding, DVR, MIP, polygons.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "render/box_walk.h"
#include "render/camera.h"
#include "render/cell_masks.h"
#include "render/entry_map.h"
#include "render/iso_skip_lanes.h"
#include "render/pixel_result.h"
#include "render/ray_counters.h"
#include "render/render_scene.h"

namespace vista {

namespace cast_detail {
// A box of anatomy (a brick, or a block of them) with its value range and label bits.
struct AnatomyRange {
  float lo, hi;
  uint32_t any, all;
};
template <bool kCount>
struct Tally;
}  // namespace cast_detail

class RayCaster {
 public:
  RayCaster();
  // Per-frame set-up: rebuilds the shading table for the frame's lights and view, and
  // precomputes what every ray shares. The scene and camera must outlive the frame.
  void begin_frame(const RenderScene& scene, const Camera& camera);
  // The same, leaving the shading table to the caller's workers: returns true when the table
  // must be rebuilt, by calling build_table_part(p, n) for every p in [0, n) before casting.
  // `few_rays`: the frame casts too few rays for the general walk's entry bounds to repay
  // their building (a millisecond on CThead; a coarse moving frame casts 5 000 rays).
  bool begin_frame_deferred(const RenderScene& scene, const Camera& camera, bool few_rays = false);
  void build_table_part(int part, int parts) { table_->rebuild_part(part, parts); }
  // Likewise, when pixel_bounds_pending() after begin_frame_deferred, the per-pixel entry bounds
  // (EntryMap::build_pixels_part) must be built, by calling build_pixel_bounds_part(p, n) for
  // every p in [0, n) before casting.
  bool pixel_bounds_pending() const { return entry_.has_pixels(); }
  void build_pixel_bounds_part(int part, int parts) { entry_.build_pixels_part(part, parts); }
  // Thread-safe after begin_frame; allocates nothing.
  RayResult cast(const Ray& ray) const { return cast_impl<false>(ray, nullptr); }
  // The same, adding what the ray cost to `counters` (one thread's own).
  RayResult cast(const Ray& ray, RayCounters& counters) const {
    return cast_impl<true>(ray, &counters);
  }

  // The rays of the frame's camera through pixel centres (x0 + k step + 0.5, y + 0.5), k < n,
  // into out[k stride] and their knots into knots[k stride] (none kept where knots is null):
  // what cast() of each returns, but a ray of a tile that the entry bounds say meets nothing
  // is not made at all (most of an image's rays, past the silhouette).
  void cast_row(int x0, int y, int step, int n, PixelResult* out, VisibilityKnots* knots,
                int stride) const {
    cast_row_impl<false>(x0, y, step, n, out, knots, stride, nullptr);
  }
  void cast_row(int x0, int y, int step, int n, PixelResult* out, VisibilityKnots* knots,
                int stride, RayCounters& counters) const {
    cast_row_impl<true>(x0, y, step, n, out, knots, stride, &counters);
  }

  const RenderScene& scene() const { return *scene_; }
  const Camera& camera() const { return *camera_; }

  // Scenes that show anatomy alone (isosurfaces with their masks, DVR or MIP; no dose,
  // ultrasound, visible structures or polygons) take a walk made for them, chosen at begin_frame.
  // Off, every ray takes the general walk: the oracle the specialised ones are tested against.
  void set_specialised(bool on) { specialised_ = on; }
  // Anatomy-only walks, and the general walk of isosurface scenes, start each ray at its
  // screen tile's entry bound (EntryMap); off, they start where the ray enters the grid, as
  // the oracle the bound is tested against.
  void set_entry_map(bool on) { entry_map_on_ = on; }
  // Isosurface frames of anatomy alone with one surface walk each packet of rays in SIMD lanes
  // to the cell before the first that may hold a crossing (iso_skip_lanes), and the scalar walk
  // goes on from there; off, the scalar walk from the entry bound, as the oracle.
  void set_iso_skip(bool on) { iso_skip_on_ = on; }
  bool skips_in_lanes() const { return iso_skip_; }
  const EntryMap& entry_map() const { return entry_; }
  // Which walk this frame's rays take. Isosurface and DVR scenes with structures, dose surfaces
  // or polygons (merged_iso, merged_dvr) take the anatomy's walk with the dose grid (and for
  // DVR the structures) walked on their own, only as far as the ray stays visible, and their
  // crossings and the polygons merged in by depth.
  enum class Variant { general, anatomy_iso, anatomy_dvr, anatomy_mip, merged_iso, merged_dvr };
  Variant variant() const { return variant_; }
  // The side, in cells, of the blocks of bricks that empty space is crossed in.
  static constexpr int kBlockCells = 4 * kBrickCells;

 private:
  // Counting is compiled out of the frames that are timed.
  template <bool kCount>
  RayResult cast_impl(const Ray& ray, RayCounters* counters) const;
  template <bool kCount>
  void cast_row_impl(int x0, int y, int step, int n, PixelResult* out, VisibilityKnots* knots,
                     int stride, RayCounters* counters) const;
  // cast_row_impl for a frame that walks packets in lanes first (iso_skip_).
  template <bool kCount>
  void cast_row_skipping(int x0, int y, int step, int n, PixelResult* out, VisibilityKnots* knots,
                         int stride, RayCounters* counters) const;
  // A ray's anatomy entry and exit bounds, looked up by its pixel.
  struct Span {
    double entry, exit;
    // The first surface's side carried into the walk at `entry` (0: none), where the lanes'
    // walk (iso_skip_lanes) found it before the cell the ray goes on from.
    int8_t side = 0;
    // The ray in the anatomy's index space, clipped to its box over [0, infinity) as
    // clip_to_anatomy clips it, where the caller has made it already (the isosurface walk).
    const IndexRay* index_ray = nullptr;
    double t_in = 0.0, t_out = 0.0;
    // The cell the walk begins in, at `entry` (its face), where the lanes found it.
    bool first_cell_known = false;
    glm::ivec3 first_cell{0};
    // That cell's one crossing, at first_root (mm along the ray, as the walk would find it:
    // where it starts in the cell plus the root), where the lanes solved it (iso_root_lanes);
    // rising: the cubic's derivative there is positive.
    bool first_root_known = false, first_rising = false;
    double first_root = 0.0;
  };
  // What cast_impl returns for a variant other than the general walk, written into *out (not
  // returned: a record copied in whole is read back across the stores that made it, which
  // stalls), with the ray's bounds when the caller has them (nullptr: looked up).
  template <bool kCount>
  void cast_specialised(const Ray& ray, RayCounters* counters, const Span* span, PixelResult* out,
                        VisibilityKnots* knots) const;
  // A packet ray whose first cell's crossing the lanes solved, on a surface opaque enough to
  // end it (iso_opaque_): the pixel cast_specialised would give it, without the walk around the
  // one cell. False, writing nothing, where the walk would not solve that cell.
  template <bool kCount>
  bool cast_lanes_hit(const Ray& ray, const Span& span, RayCounters* counters, PixelResult* out,
                      VisibilityKnots* knots) const;
  // The specialised walks (anatomy_caster.cpp), for a ray already found finite, into *out
  // (set_missed before). kMerged: with the structures, the dose grid's surfaces and the
  // polygons merged in.
  template <bool kCount, bool kMerged>
  void cast_iso(const Ray& ray, cast_detail::Tally<kCount>& count, const Span* span,
                PixelResult* out, VisibilityKnots* knots) const;
  template <bool kCount, bool kMerged>
  void cast_dvr(const Ray& ray, cast_detail::Tally<kCount>& count, const Span* span,
                PixelResult* out, VisibilityKnots* knots) const;
  template <bool kCount>
  void cast_anatomy_mip(const Ray& ray, cast_detail::Tally<kCount>& count, PixelResult* out) const;
  // Narrows [t_min, t_max] to the part of the ray left by cutting away the viewer's side.
  void cut_away_range(const Ray& ray, double* t_min, double* t_max) const;

  // Whether anatomy brick b holds a visible structure's boundary (its cells must be read).
  bool boundary_in_brick(size_t b) const;
  // Whether any anatomy surface may cross the cell with this bit of brick b (masks_ set).
  bool needs_solving(size_t b, int bit) const;

  // Blocks of kBlock^3 anatomy bricks with their value ranges and label bits, gathered from
  // the bricks each frame (tens of microseconds), so they are never stale.
  struct BrickBlocks {
    static constexpr int kCells = kBlockCells;
    static constexpr int kBlock = kCells / kBrickCells;
    glm::ivec3 count{0};
    std::vector<cast_detail::AnatomyRange> range;
    void rebuild(const RenderScene& scene);
    size_t index(const glm::ivec3& cell) const {
      return size_t(cell.x / kCells) +
             size_t(count.x) *
                 (size_t(cell.y / kCells) + size_t(count.y) * size_t(cell.z / kCells));
    }
    static void bounds(const glm::ivec3& cell, const glm::ivec3& dims, glm::ivec3* lo,
                       glm::ivec3* hi) {
      for (int a = 0; a < 3; ++a) {
        (*lo)[a] = (cell[a] / kCells) * kCells;
        (*hi)[a] = std::min((*lo)[a] + kCells, dims[a] - 1);
      }
    }
  };
  BrickBlocks macro_;
  EntryMap entry_;            // the anatomy's
  EntryMap dose_entry_;       // the dose grid's, for the general and merged walks
  EntryMap structure_entry_;  // the visible structures' boundaries, for the merged DVR walk
  bool entry_map_on_ = true;
  bool iso_skip_on_ = true;
  bool iso_skip_ = false;    // this frame's rows take the lanes' walk first
  bool iso_opaque_ = false;  // and its surface ends a ray at its first crossing
  IsoSkipGrid skip_grid_;
  bool general_entry_ = false;  // the general walk starts at the grids' entry bounds
  // A ray whose anatomy bound is INFINITY meets nothing: the anatomy-only walks, bounds built.
  bool misses_by_bound_ = false;

  const RenderScene* scene_ = nullptr;
  const CellMasks* masks_ = nullptr;               // the scene's, when they answer for this frame
  const TransferMasks* transfer_masks_ = nullptr;  // likewise
  const MipColumns* mip_columns_ = nullptr;        // likewise
  const Camera* camera_ = nullptr;
  std::unique_ptr<ShadingTable> table_;
  uint32_t visible_structures_ = 0;
  bool cut_away_ = false;
  bool specialised_ = true;
  Variant variant_ = Variant::general;
  double eye_side_ = 0.0;  // sign of the eye's distance to the cut plane
};

}  // namespace vista
