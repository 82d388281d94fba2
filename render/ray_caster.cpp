// The per-ray integrator: walks the anatomy, dose and ultrasound grids in step, finds every surface
// crossing in each cell exactly, and composites crossings, DVR pieces and polygons in depth order.
#include "render/ray_caster.h"

#include <algorithm>
#include <cmath>

#include "render/box_walk.h"
#include "render/cell_masks.h"
#include "render/grid_walker.h"
#include "render/iso_root_lanes.h"
#include "render/ray_compositing.h"
#include "render/row_ray_lanes.h"
#include "render/secondary_events.h"
#include "render/simd_minmax.h"
#include "render/trilinear.h"

namespace vista {
// Named, not anonymous: the counting and plain instantiations of RayCaster::cast_impl hold
// these types, and a member template may not use types of internal linkage.
namespace cast_detail {

// A grid whose isosurfaces are shaded from gradients computed on the fly (dose, ultrasound):
// volumes that change while the session runs, so nothing is precomputed for them.
struct DynamicGrid {
  const RenderVolume* volume = nullptr;
  const std::vector<IsoSurface>* surfaces = nullptr;
  const TransferFunction* transfer = nullptr;  // ultrasound: its own DVR, when the scene has one
  EventKind kind = EventKind::dose;
  GridWalker walker;
  glm::dmat3 to_patient{1.0};
  int8_t side[kMaxDoseSurfaces > kMaxUltrasoundSurfaces ? kMaxDoseSurfaces
                                                        : kMaxUltrasoundSurfaces] = {};
  size_t brick = SIZE_MAX;  // the brick last found to matter
  float corners[8] = {};    // of the current cell, for the gradients at its crossings
  bool active() const { return walker.entered && !walker.done; }
};

}  // namespace cast_detail

using namespace cast_detail;

RayCaster::RayCaster() : table_(std::make_unique<ShadingTable>()) {}

void RayCaster::BrickBlocks::rebuild(const RenderScene& s) {
  const BrickGrid& g = s.anatomy->bricks();
  count = (g.bricks + kBlock - 1) / kBlock;
  const size_t n = size_t(count.x) * count.y * count.z;
  if (range.size() != n) range.resize(n);  // only when the anatomy grid changes
  for (AnatomyRange& r : range) r = {INFINITY, -INFINITY, 0u, ~0u};
  for (int bz = 0; bz < g.bricks.z; ++bz)
    for (int by = 0; by < g.bricks.y; ++by)
      for (int bx = 0; bx < g.bricks.x; ++bx) {
        const size_t b = size_t(bx) + size_t(g.bricks.x) * (size_t(by) + size_t(g.bricks.y) * bz);
        const AnatomyRange br = brick_range(s, b);
        AnatomyRange& r =
            range[size_t(bx / kBlock) +
                  size_t(count.x) * (size_t(by / kBlock) + size_t(count.y) * (bz / kBlock))];
        r.lo = std::min(r.lo, br.lo);
        r.hi = std::max(r.hi, br.hi);
        r.any |= br.any;
        r.all &= br.all;
      }
}

bool RayCaster::boundary_in_brick(size_t b) const {
  const RenderScene& s = *scene_;
  if (!s.labels || !visible_structures_) return false;
  if (!s.label_bricks) return true;
  return ((s.label_bricks->any[b] & ~s.label_bricks->all[b]) & visible_structures_) != 0;
}

bool RayCaster::needs_solving(size_t b, int bit) const {
  for (size_t i = 0; i < scene_->anatomy_surfaces.size(); ++i)
    if (CellMasks::test(masks_->solve(b, i), bit)) return true;
  return false;
}

void RayCaster::begin_frame(const RenderScene& scene, const Camera& camera) {
  if (begin_frame_deferred(scene, camera)) build_table_part(0, 1);
  build_pixel_bounds_part(0, 1);
}

bool RayCaster::begin_frame_deferred(const RenderScene& scene, const Camera& camera,
                                     bool few_rays) {
  validate_render_scene(scene);
  scene_ = &scene;
  camera_ = &camera;
  const bool rebuild = table_->prepare(scene.lighting, camera.forward);
  if (scene.anatomy) macro_.rebuild(scene);
  masks_ = scene.mode == RenderMode::isosurface && scene.anatomy_masks &&
                   scene.anatomy_masks->matches(scene.anatomy, scene.anatomy_surfaces)
               ? scene.anatomy_masks
               : nullptr;
  const bool dvr = scene.mode == RenderMode::dvr || scene.mode == RenderMode::dvr_shaded;
  transfer_masks_ =
      dvr && scene.anatomy_transfer_masks &&
              scene.anatomy_transfer_masks->matches(scene.anatomy, scene.transfer_function)
          ? scene.anatomy_transfer_masks
          : nullptr;
  mip_columns_ = scene.mode == RenderMode::mip && scene.anatomy_mip_columns &&
                         scene.anatomy_mip_columns->matches(scene.anatomy)
                     ? scene.anatomy_mip_columns
                     : nullptr;
  visible_structures_ = 0;
  for (size_t k = 0; k < scene.structures.size(); ++k)
    if (scene.structures[k].visible && scene.structures[k].opacity > 0.0f)
      visible_structures_ |= 1u << k;
  const int cp = scene.cut_plane.polygon_index;
  cut_away_ = scene.cut_plane.cut_away_viewer_side && cp >= 0 && cp < int(scene.polygons.size());
  if (cut_away_) {
    const Plane& plane = scene.polygons[cp].plane;
    // For an orthographic view the viewer is far back along -forward.
    const glm::dvec3 viewer = camera.projection == Camera::Projection::orthographic
                                  ? camera.eye - camera.forward * 1e9
                                  : camera.eye;
    eye_side_ = plane.signed_distance(viewer) >= 0.0 ? 1.0 : -1.0;
  }
  variant_ = Variant::general;
  const bool mip = scene.mode == RenderMode::mip;
  // What the general walk would merge besides the anatomy (MIP ignores all but the anatomy).
  const bool ultrasound = scene.ultrasound && (!scene.ultrasound_surfaces.empty() ||
                                               !scene.ultrasound_transfer.empty());
  const bool others = (scene.dose && !scene.dose_surfaces.empty()) || ultrasound ||
                      (scene.labels && visible_structures_) || !scene.polygons.empty();
  if (specialised_ && scene.anatomy && scene.empty_space_skipping) {
    if (mip)
      variant_ = Variant::anatomy_mip;
    else if (scene.mode == RenderMode::isosurface && masks_ && !others)
      variant_ = Variant::anatomy_iso;
    else if (scene.mode == RenderMode::isosurface && masks_ && !ultrasound)
      variant_ = Variant::merged_iso;
    else if (dvr && transfer_masks_ && !others)
      variant_ = Variant::anatomy_dvr;
    else if (dvr && transfer_masks_ && !ultrasound)
      variant_ = Variant::merged_dvr;
  }
  // Rays start at their tile's entry bound: the first brick that matters, of the anatomy and
  // (for the merged walks and the general walk of an isosurface scene) of the dose grid. Not
  // for DVR in the general walk, whose steps count from where the ray enters the grid, nor with
  // an ultrasound grid (likewise); the bounds for the walks besides the anatomy's own not in
  // frames of too few rays to repay them.
  entry_.disable();
  dose_entry_.disable();
  structure_entry_.disable();
  for (EntryMap* map : {&dose_entry_, &structure_entry_}) map->reserve(camera);
  // Per-pixel bounds for the anatomy's walks, in frames that cast most of their pixels.
  const bool pixel_bounds = scene.anatomy && !mip;
  entry_.reserve(camera, pixel_bounds ? scene.anatomy : nullptr);
  general_entry_ = false;
  const bool general_iso = variant_ == Variant::general && scene.mode == RenderMode::isosurface &&
                           scene.empty_space_skipping && !scene.ultrasound &&
                           (scene.anatomy || scene.dose);
  const bool iso_bounds =
      entry_map_on_ && !few_rays && (variant_ == Variant::merged_iso || general_iso);
  // The anatomy's walks see structures (the isosurface's) or not (DVR's: their own walk).
  const uint32_t structures_bound = iso_bounds ? visible_structures_ : 0u;
  if (scene.anatomy && (iso_bounds || (entry_map_on_ && (variant_ == Variant::anatomy_iso ||
                                                         variant_ == Variant::anatomy_dvr ||
                                                         variant_ == Variant::merged_dvr))))
    entry_.build(
        *scene.anatomy, camera,
        [&](size_t b, BrickCellBox* box) {
          if (anatomy_range_is_empty(scene, brick_range(scene, b), -INFINITY, structures_bound,
                                     false))
            return false;
          // A structure's boundary is read cell by cell, anywhere in the brick.
          if (structures_bound && boundary_in_brick(b)) return true;
          // Else only the cells a surface may cross, or the transfer function may show, matter.
          uint64_t cells[8];
          if (masks_) {
            masks_->solve_any(b, cells);
          } else if (transfer_masks_) {
            for (int w = 0; w < 8; ++w) cells[w] = transfer_masks_->cells(b)[w];
          } else {
            return true;
          }
          return cell_mask_box(cells, box);
        },
        pixel_bounds && !few_rays);
  const bool dose_bound =
      iso_bounds || (entry_map_on_ && !few_rays && variant_ == Variant::merged_dvr);
  if (dose_bound && scene.dose && !scene.dose_surfaces.empty()) {
    const BrickGrid& bricks = scene.dose->bricks();
    dose_entry_.build(*scene.dose, camera, [&](size_t b) {
      for (const IsoSurface& iso : scene.dose_surfaces)
        if (side_without_solving(bricks.lo[b], bricks.hi[b], iso.value) == 0) return true;
      return false;
    });
  }
  if (dose_bound && variant_ == Variant::merged_dvr && scene.labels && scene.label_bricks &&
      visible_structures_) {
    const LabelBricks& labels = *scene.label_bricks;
    structure_entry_.build(*scene.anatomy, camera, [&](size_t b) {
      return ((labels.any[b] & ~labels.all[b]) & visible_structures_) != 0;
    });
  }
  // The general walk starts at the nearest bound, so a grid whose bound cannot be had bounds
  // nothing. (The merged walks take each grid's own: 0 where it has none.)
  misses_by_bound_ =
      entry_.enabled() && (variant_ == Variant::anatomy_iso || variant_ == Variant::anatomy_dvr);
  general_entry_ = general_iso && iso_bounds && (!scene.anatomy || entry_.enabled()) &&
                   (!scene.dose || scene.dose_surfaces.empty() || dose_entry_.enabled());
  // The lanes index voxels and mask words with 32-bit offsets.
  const RenderVolume* anatomy = scene.anatomy;
  // Perspective only: the rows make their rays in lanes as a perspective camera's (the entry
  // bounds, which the lanes start from, are off for other cameras anyway).
  iso_skip_ = iso_skip_on_ && variant_ == Variant::anatomy_iso && entry_.has_pixels() && masks_ &&
              camera.projection == Camera::Projection::perspective &&
              scene.anatomy_surfaces.size() == 1 &&
              anatomy->bricked_voxel_count() * (anatomy->holds_u16() ? 2 : 4) < (size_t(1) << 31);
  // The one composite of a crossing leaves the ray's opacity at the surface's.
  iso_opaque_ = iso_skip_ && !(scene.anatomy_surfaces[0].opacity < scene.opacity_cutoff);
  if (iso_skip_) {
    skip_grid_.solve = reinterpret_cast<const uint32_t*>(masks_->solve_any_words());
    skip_grid_.voxels = anatomy->bricked_voxels();
    skip_grid_.u16 = anatomy->holds_u16();
    for (int a = 0; a < 3; ++a) {
      skip_grid_.cells[a] = anatomy->geometry().dims[a] - 1;
      skip_grid_.bricks[a] = anatomy->bricks().bricks[a];
    }
    skip_grid_.iso = scene.anatomy_surfaces[0].value;
  }
  return rebuild;
}

void RayCaster::cut_away_range(const Ray& ray, double* t_min, double* t_max) const {
  const Plane& plane = scene_->polygons[scene_->cut_plane.polygon_index].plane;
  const double d0 = plane.signed_distance(ray.origin) * eye_side_;
  const double dn = glm::dot(ray.direction, plane.normal) * eye_side_;
  // Keep where the signed distance (eye side positive) is <= 0.
  if (dn < 0.0)
    *t_min = std::max(*t_min, -d0 / dn);
  else if (d0 > 0.0 || dn == 0.0)
    *t_max = (d0 <= 0.0) ? INFINITY : -1.0;
  else
    *t_max = std::min(*t_max, -d0 / dn);
}

template <bool kCount>
void RayCaster::cast_row_impl(int x0, int y, int step, int n, PixelResult* out,
                              VisibilityKnots* knots, int stride, RayCounters* counters) const {
  const Camera& cam = *camera_;
  // The anatomy's bounds, for the walks that take them; a ray that meets no anatomy that
  // matters is not made where nothing else may show (the anatomy-only walks).
  const bool bounded = entry_.enabled() && variant_ != Variant::general &&
                       variant_ != Variant::anatomy_mip && y < cam.height;
  // Each ray's knots go here, in the nearest cache, and are kept apart only where the record
  // cannot hold them (store_knots).
  VisibilityKnots ray_knots;
  if (iso_skip_ && bounded)
    return cast_row_skipping<kCount>(x0, y, step, n, out, knots, stride, counters);
  for (int k = 0; k < n; ++k, out += stride) {
    VisibilityKnots* kn = knots ? knots + size_t(k) * size_t(stride) : nullptr;
    const int x = x0 + k * step;
    Span span;
    const bool known = bounded && x < cam.width;
    if (known) {
      entry_.pixel_span(x, y, &span.entry, &span.exit);
      if (misses_by_bound_ && span.entry == INFINITY) {
        set_missed(out);
        if (kCount) ++counters->rays;
        continue;
      }
    }
    const Ray ray = cam.ray(x + 0.5, y + 0.5);
    if (variant_ == Variant::general) {
      store_ray(cast_impl<kCount>(ray, counters), out, kn);
    } else {
      cast_specialised<kCount>(ray, counters, known ? &span : nullptr, out, &ray_knots);
      store_knots(ray_knots, out, kn);
    }
  }
}
template <bool kCount>
void RayCaster::cast_row_skipping(int x0, int y, int step, int n, PixelResult* out,
                                  VisibilityKnots* knots, int stride, RayCounters* counters) const {
  const Camera& cam = *camera_;
  const RenderVolume& grid = *scene_->anatomy;
  const glm::dmat4& T = grid.T_index_patient();
  const glm::ivec3 dims = grid.geometry().dims;
  VisibilityKnots ray_knots;
  // The row's rays that meet a brick that matters, 16 at a time: the lanes stay full however
  // few of a row's pixels are, and neighbours along the row stay near each other.
  IsoSkipRays packet;
  IsoSkipStops stops;
  IsoRootCells root_cells;
  const NormalVolume* normals = scene_->anatomy_normals;
  const ShadingTable* table = table_.get();
  IsoRoots roots;
  double root_from[kIsoSkipLanes];  // where each stop cell's stretch begins along its ray
  IndexRay index_rays[kIsoSkipLanes];
  Ray rays[kIsoSkipLanes];
  Span spans[kIsoSkipLanes];
  double start[kIsoSkipLanes];
  int index[kIsoSkipLanes];
  int m = 0;
  auto cast_packet = [&] {
    for (int j = m; j < kIsoSkipLanes; ++j) {
      packet.len[j] = -1.0f;
      packet.qx[j] = packet.qy[j] = packet.qz[j] = 0.0f;
      packet.dx[j] = packet.dy[j] = packet.dz[j] = 0.0f;
    }
    vista::iso_skip(skip_grid_, packet, &stops);
    bool any_cell = false;
    for (int j = 0; j < kIsoSkipLanes; ++j) {
      root_cells.len[j] = -1.0;
      if (j >= m) continue;
      Span& span = spans[j];
      const int a = stops.axis[j];
      if (!(packet.len[j] >= 0.0f)) {
      } else if (stops.from[j] == INFINITY) {
        span.entry = INFINITY;
      } else if (stops.side[j] != 0 && a >= 0) {
        // From the face the ray entered its stop cell by, found as the walk finds it (the cell
        // before it ends there), with the side carried in.
        const IndexRay& r = index_rays[j];
        const int face = r.step[a] > 0 ? stops.cell[a][j] : stops.cell[a][j] + 1;
        span.entry = std::max(span.entry, (double(face) - r.o[a]) * r.inv_d[a]);
        span.side = int8_t(stops.side[j]);
        span.first_cell_known = true;
        span.first_cell = {stops.cell[0][j], stops.cell[1][j], stops.cell[2][j]};
      } else if (stops.from[j] > 0.0f) {
        span.entry = std::max(span.entry, start[j] + double(stops.from[j]));
      }
      if (!span.first_cell_known) continue;
      // The stop cell as cast_iso will visit it first: its stretch, corners and carried side.
      const IndexRay& r = index_rays[j];
      const double t_start = std::max(span.t_in, span.entry);
      const double t_end = std::min(span.t_out, span.exit);
      if (!(t_end > t_start)) continue;
      const glm::ivec3 c = span.first_cell;
      const double t_exit = cell_exit(r, c, t_start, t_end);
      if (!(t_exit > t_start)) continue;
      const glm::dvec3 p0 = r.at(t_start) - glm::dvec3(c);
      float corners[8];
      grid.cell_corners(c.x, c.y, c.z, corners);
      for (int q = 0; q < 8; ++q) root_cells.corner[q][j] = corners[q];
      for (int q = 0; q < 3; ++q) {
        root_cells.p0[q][j] = p0[q];
        root_cells.d[q][j] = r.d[q];
      }
      root_cells.len[j] = t_exit - t_start;
      root_from[j] = t_start;
      root_cells.side[j] = span.side;
      any_cell = true;
      // The cell's shading-table entries, wanted when the ray is shaded below: fetched for the
      // whole packet ahead of time, as one ray's wait on them (the table is 1 MB) left the core
      // idle.
      if (normals && table) {
        uint16_t codes[8];
        normals->cell_codes(c, codes);
        for (int q = 0; q < 8; ++q) __builtin_prefetch(&(*table)[codes[q]]);
      }
    }
    if (any_cell) iso_first_roots(root_cells, scene_->anatomy_surfaces[0].value, &roots);
    for (int j = 0; j < m; ++j) {
      const int k = index[j];
      PixelResult* o = out + size_t(k) * size_t(stride);
      Span& span = spans[j];
      if (any_cell && root_cells.len[j] >= 0.0 && roots.solved[j] != 0.0) {
        span.first_root_known = true;
        span.first_root = root_from[j] + roots.s[j];
        span.first_rising = roots.rising[j] != 0.0;
      }
      if (span.entry == INFINITY) {
        set_missed(o);
        if (kCount) ++counters->rays;
        continue;
      }
      if (!(span.first_root_known && iso_opaque_ &&
            cast_lanes_hit<kCount>(rays[j], span, counters, o, &ray_knots)))
        cast_specialised<kCount>(rays[j], counters, &span, o, &ray_knots);
      store_knots(ray_knots, o, knots ? knots + size_t(k) * size_t(stride) : nullptr);
    }
    m = 0;
  };
  // Each ray as the anatomy walk would start it: clipped to the grid's box as clip_to_anatomy
  // clips it (which the walk then takes as made), and the point where its span begins there. A
  // camera's (perspective: iso_skip_) in SIMD lanes, to the same doubles.
  double pixel_x[kIsoSkipLanes];
  RowRays lane_rays;
  // A perspective camera's rays all start at its eye: in index space once, the same value.
  const RowRayFrame frame = row_ray_frame(cam, T, dims, y);
  const glm::dvec3 eye_index(frame.o[0], frame.o[1], frame.o[2]);
  auto make_rays = [&] {
    row_rays(frame, pixel_x, m, &lane_rays);
    for (int j = 0; j < m; ++j) {
      Span& span = spans[j];
      Ray& ray = rays[j];
      ray = {cam.eye,
             {lane_rays.dir[0][j], lane_rays.dir[1][j], lane_rays.dir[2][j]},
             {pixel_x[j], y + 0.5}};
      const glm::dvec3 org = eye_index;
      const glm::dvec3 d(lane_rays.d[0][j], lane_rays.d[1][j], lane_rays.d[2][j]);
      const bool clipped = lane_rays.clipped[j] != 0.0;
      if (clipped) {
        IndexRay& r = index_rays[j];
        r.o = org;
        r.d = d;
        for (int a = 0; a < 3; ++a) {
          r.step[a] = d[a] > 0.0 ? 1 : (d[a] < 0.0 ? -1 : 0);
          r.inv_d[a] = lane_rays.inv_d[a][j];
        }
        span.t_in = lane_rays.t_in[j];
        span.t_out = lane_rays.t_out[j];
      }
      packet.len[j] = -1.0f;
      packet.qx[j] = packet.qy[j] = packet.qz[j] = 0.0f;
      packet.dx[j] = packet.dy[j] = packet.dz[j] = 0.0f;
      if (!clipped) {
        span.entry = INFINITY;  // the walk would find it misses the box
        continue;
      }
      span.index_ray = &index_rays[j];
      const double lo = std::max(span.t_in, span.entry), hi = std::min(span.t_out, span.exit);
      // A ray from inside the grid (its eye's cell is always solved) is the scalar walk's alone.
      if (span.t_in > 0.0 && lo < hi) {
        start[j] = lo;
        const glm::dvec3 q = org + d * lo;
        packet.qx[j] = float(q.x), packet.qy[j] = float(q.y), packet.qz[j] = float(q.z);
        packet.dx[j] = float(d.x), packet.dy[j] = float(d.y), packet.dz[j] = float(d.z);
        packet.len[j] = float(std::min(hi - lo, 1e30));
      }
    }
  };
  // With step 1, each tile's bound is looked up once, at its first pixel in the row.
  int tile_last = -1;
  double tile = 0.0;
  for (int k = 0; k < n; ++k) {
    const int x = x0 + k * step;
    PixelResult* o = out + size_t(k) * size_t(stride);
    if (step == 1 && x < cam.width && k > tile_last) {
      tile = entry_.tile_entry(x, y);
      tile_last = std::min(n, k + EntryMap::kTile - x % EntryMap::kTile) - 1;
      if (tile == INFINITY) {
        // The rest of the tile's pixels in this row meet nothing either.
        for (;; ++k, o += stride) {
          set_missed(o);
          if (kCount) ++counters->rays;
          if (k == tile_last) break;
        }
        continue;
      }
    }
    if (x >= cam.width) {  // no bound: as cast_row_impl's rays without one
      cast_specialised<kCount>(cam.ray(x + 0.5, y + 0.5), counters, nullptr, o, &ray_knots);
      store_knots(ray_knots, o, knots ? knots + size_t(k) * size_t(stride) : nullptr);
      continue;
    }
    // Most of an image's pixels meet nothing: looked up and done before anything is made.
    double entry, exit;
    if (step == 1)
      entry_.pixel_span_in_tile(x, y, tile, &entry, &exit);
    else
      entry_.pixel_span(x, y, &entry, &exit);
    if (entry == INFINITY) {
      set_missed(o);
      if (kCount) ++counters->rays;
      continue;
    }
    Span& span = spans[m];
    span.entry = entry;
    span.exit = exit;
    span.side = 0;
    span.index_ray = nullptr;
    span.first_cell_known = false;
    span.first_root_known = false;
    pixel_x[m] = x + 0.5;
    index[m++] = k;
    if (m == kIsoSkipLanes) {
      make_rays();
      cast_packet();
    }
  }
  if (m > 0) {
    make_rays();
    cast_packet();
  }
}

template void RayCaster::cast_row_impl<false>(int, int, int, int, PixelResult*, VisibilityKnots*,
                                              int, RayCounters*) const;
template void RayCaster::cast_row_impl<true>(int, int, int, int, PixelResult*, VisibilityKnots*,
                                             int, RayCounters*) const;

template <bool kCount>
void RayCaster::cast_specialised(const Ray& ray, RayCounters* counters, const Span* span,
                                 PixelResult* out, VisibilityKnots* knots) const {
  Tally<kCount> count{counters};
  count(&RayCounters::rays);
  set_missed(out);
  if (!finite_ray(ray)) return;
  switch (variant_) {
    case Variant::anatomy_iso:
      return cast_iso<kCount, false>(ray, count, span, out, knots);
    case Variant::merged_iso:
      return cast_iso<kCount, true>(ray, count, span, out, knots);
    case Variant::anatomy_mip:
      return cast_anatomy_mip(ray, count, out);
    case Variant::anatomy_dvr:
      return cast_dvr<kCount, false>(ray, count, span, out, knots);
    case Variant::merged_dvr:
      return cast_dvr<kCount, true>(ray, count, span, out, knots);
    case Variant::general:
      break;
  }
}

template <bool kCount>
RayResult RayCaster::cast_impl(const Ray& ray, RayCounters* counters) const {
  if (variant_ != Variant::general) {
    RayResult r;
    cast_specialised<kCount>(ray, counters, nullptr, &r, &r);
    return r;
  }
  const RenderScene& s = *scene_;
  Tally<kCount> count{counters};
  count(&RayCounters::rays);
  RayResult result;
  Accumulator acc(&result, &result);
  const glm::dvec3 dir = ray.direction;
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(ray.origin[a]) || !std::isfinite(dir[a])) return result;

  double t_min = 0.0, t_max = INFINITY;
  if (cut_away_) cut_away_range(ray, &t_min, &t_max);

  const bool mip = s.mode == RenderMode::mip;
  const bool dvr = s.mode == RenderMode::dvr || s.mode == RenderMode::dvr_shaded;
  // Polygon hits, found once at ray set-up and sorted by depth.
  PolygonHits polys;
  if (!mip) polys.find(s, ray);
  const double* poly_t = polys.t;
  const uint8_t* poly_i = polys.index;
  const int n_poly = polys.n;
  int next_poly = 0;

  if (general_entry_) {
    // Nothing that matters lies nearer than the grids' bounds and the first polygon: the walk
    // starts there, and a ray meeting none of them is done.
    double entry = s.anatomy ? entry_.entry(ray) : INFINITY;
    if (s.dose && !s.dose_surfaces.empty()) entry = std::min(entry, dose_entry_.entry(ray));
    if (n_poly > 0) entry = std::min(entry, poly_t[0]);
    if (entry == INFINITY) return result;
    t_min = std::max(t_min, entry);
  }
  GridWalker anat;
  glm::dmat3 anat_to_patient(1.0);
  bool entering = false;
  if (s.anatomy) {
    const glm::dmat4& T = s.anatomy->T_index_patient();
    entering = anat.start(glm::dvec3(T * glm::dvec4(ray.origin, 1.0)), glm::dmat3(T) * dir,
                          s.anatomy->geometry().dims, t_min, t_max);
    anat_to_patient = glm::transpose(glm::dmat3(T));
  }
  DynamicGrid dyn[2];
  dyn[0].volume = s.dose;
  dyn[0].surfaces = &s.dose_surfaces;
  dyn[1].volume = s.ultrasound;
  dyn[1].surfaces = &s.ultrasound_surfaces;
  dyn[1].kind = EventKind::ultrasound;
  if (!s.ultrasound_transfer.empty()) dyn[1].transfer = &s.ultrasound_transfer;
  for (DynamicGrid& g : dyn) {
    if (!g.volume || (g.surfaces->empty() && !g.transfer) || mip) continue;
    const glm::dmat4& T = g.volume->T_index_patient();
    entering |= g.walker.start(glm::dvec3(T * glm::dvec4(ray.origin, 1.0)), glm::dmat3(T) * dir,
                               g.volume->geometry().dims, t_min, t_max);
    g.to_patient = glm::transpose(glm::dmat3(T));
  }

  if (entering) count(&RayCounters::rays_entering);

  Event events[kMaxEvents];
  double mip_max = -INFINITY;
  const DvrSteps a_steps{anat.t_in, anat.t_out, s.dvr_step_mm};
  // The sample of the anatomy step last asked for: a step split over several segments reads
  // its sample once.
  double a_sampled_step = -1.0;
  DvrSample a_sample;
  // Rays end at the cutoff only between anatomy steps, as for whole steps: a step whose first
  // pieces pass it is composited to its end (a_hold).
  double a_hold = -INFINITY;
  // The pieces of the step whose middle lies ahead, held until the walk reaches its cell, so
  // its sample is read from that cell rather than looked up here (a surface or the ultrasound
  // that needs them composited first has the sample looked up then).
  double held_step = -1.0, held_length = 0.0;
  // The step holding the cursor, found from the last one without a division where it can be.
  double a_step = 0.0;
  auto anatomy_step_holding = [&](double cursor) {
    if (a_steps.begin(a_step) <= cursor) {
      if (cursor < a_steps.t_in + (a_step + 1.0) * a_steps.h) return a_step;
      if (cursor < a_steps.t_in + (a_step + 2.0) * a_steps.h) return a_step += 1.0;
    }
    return a_step = step_index(cursor, a_steps.t_in, a_steps.h);
  };
  // The ultrasound's DVR steps from where the ray enters its grid, as the anatomy's do.
  const double us_origin = dyn[1].walker.t_in;
  const double h_us = s.ultrasound_step_mm;
  double us_cell_entry = us_origin;
  double t = 0.0;
  // Side of each surface at the end of the last segment (0: not yet known on this ray).
  int8_t anat_side[kMaxAnatomySurfaces] = {};
  uint32_t struct_inside = 0, struct_known = 0;

  const bool skip = s.empty_space_skipping;
  // Whether the ray starts inside each grid (the eye there), not entering through its faces.
  const bool anat_eye_inside = anat.t_in <= 0.0;
  const bool dyn_eye_inside[2] = {dyn[0].walker.t_in <= 0.0, dyn[1].walker.t_in <= 0.0};
  // Bricks already found to matter, so each is tested once per visit rather than per cell.
  size_t anat_brick = SIZE_MAX;
  size_t anat_block = SIZE_MAX;  // the block of bricks last found to matter
  AnatomyRange anat_skipped{};   // the range of the brick or block being skipped
  while (acc.alpha < s.opacity_cutoff || t < a_hold) {
    const bool anat_active = anat.entered && !anat.done;
    // The anatomy brick of the current cell, for skipping and the brick-level tests below
    // (skip_brick keeps the cell, so it stays valid for this segment).
    const size_t anat_b = anat_active ? s.anatomy->bricks().index(anat.cell) : 0;
    if (skip && anat_active && !anat.skipping && anat_b != anat_brick) {
      count(&RayCounters::bricks_tested);
      const bool at_eye = anat_eye_inside && t == anat.t_in;
      // A whole block of bricks first: most of a ray's empty space is crossed in one step.
      const size_t m = macro_.index(anat.cell);
      if (m != anat_block &&
          anatomy_range_is_empty(s, macro_.range[m], mip_max, visible_structures_, at_eye)) {
        glm::ivec3 lo, hi;
        macro_.bounds(anat.cell, anat.dims, &lo, &hi);
        anat.skip_box(lo, hi);
        anat_skipped = macro_.range[m];
        count(&RayCounters::bricks_skipped);
      } else if (anat_block = m, anat_skipped = brick_range(s, anat_b);
                 anatomy_range_is_empty(s, anat_skipped, mip_max, visible_structures_, at_eye)) {
        anat.skip_brick();
        count(&RayCounters::bricks_skipped);
      } else {
        anat_brick = anat_b;
      }
    }
    for (DynamicGrid& g : dyn) {
      if (!skip || !g.active() || g.walker.skipping) continue;
      const size_t b = g.volume->bricks().index(g.walker.cell);
      if (b == g.brick) continue;
      const float blo = g.volume->bricks().lo[b], bhi = g.volume->bricks().hi[b];
      bool empty = !g.transfer || g.transfer->transparent_over(blo, bhi);
      for (const IsoSurface& iso : *g.surfaces)
        empty = empty && side_without_solving(blo, bhi, iso.value,
                                              dyn_eye_inside[&g - dyn] && t == g.walker.t_in) != 0;
      count(&RayCounters::bricks_tested);
      if (empty) {
        g.walker.skip_brick();
        count(&RayCounters::bricks_skipped);
      } else {
        g.brick = b;
      }
    }
    double t_end = std::max(t, std::min({anat.next_boundary(), dyn[0].walker.next_boundary(),
                                         dyn[1].walker.next_boundary()}));
    const bool grids_left = !anat.done || !dyn[0].walker.done || !dyn[1].walker.done;
    if (!grids_left) {
      if (next_poly >= n_poly) break;
      t_end = INFINITY;
    }
    int n = 0;
    const double len = t_end - t;

    // Anatomy: isosurfaces, structures, and the cubic reused by DVR and MIP.
    float ac[8];
    uint32_t cb[8] = {};  // label bits at the anatomy cell's corners
    RayCubic a_cubic;
    glm::dvec3 a_p0(0.0);
    bool have_a_cubic = false;
    bool a_shown = false;  // DVR: the cell's corners are read and the transfer function shows them
    if (anat_active && len > 0.0) count(&RayCounters::segments);
    if (anat_active && len > 0.0 && anat.skipping) {
      // A skipped brick: every surface keeps one side throughout; only a side flip at the
      // brick's entry face (rounding in the previous cell) is a crossing.
      const AnatomyRange& r = anat_skipped;
      if (s.mode == RenderMode::isosurface) {
        for (size_t i = 0; i < s.anatomy_surfaces.size(); ++i) {
          const int8_t known = side_without_solving(r.lo, r.hi, s.anatomy_surfaces[i].value);
          carry_known_side(&anat_side[i], known, t, EventKind::anatomy, i, events, &n);
        }
      }
      if (s.labels && visible_structures_ && !mip)
        carry_known_structures(visible_structures_, r.all, t, &struct_inside, &struct_known, events,
                               &n);
    } else if (anat_active && len > 0.0 && masks_ && !(anat_eye_inside && t == anat.t_in) &&
               !boundary_in_brick(anat_b) &&
               !needs_solving(anat_b, CellMasks::cell_bit(anat.cell))) {
      // An active brick's cell that no surface crosses: its sides come from the masks,
      // without reading its corners (and structures, with no boundary in the brick, as the
      // brick is).
      const int bit = CellMasks::cell_bit(anat.cell);
      for (size_t i = 0; i < s.anatomy_surfaces.size(); ++i) {
        const int8_t known = CellMasks::test(masks_->inside(anat_b, i), bit) ? 1 : -1;
        carry_known_side(&anat_side[i], known, t, EventKind::anatomy, i, events, &n);
      }
      if (s.labels && visible_structures_) {
        const uint32_t all = s.label_bricks->all[anat_b];
        for (int c = 0; c < 8; ++c) cb[c] = all;
        carry_known_structures(visible_structures_, all, t, &struct_inside, &struct_known, events,
                               &n);
      }
    } else if (anat_active && len > 0.0) {
      s.anatomy->cell_corners(anat.cell.x, anat.cell.y, anat.cell.z, ac);
      count(&RayCounters::cells_loaded);
      float lo, hi;
      corner_range_scalar(ac, &lo, &hi);
      a_p0 = anat.local(t);
      auto cubic = [&] {
        if (!have_a_cubic) a_cubic = trilinear_along_ray(ac, a_p0, anat.d);
        have_a_cubic = true;
        return a_cubic;
      };
      if (mip) {
        mip_max = std::max(mip_max, ray_cubic_max(cubic(), len));
        count(&RayCounters::cubics_solved);
      } else if (s.mode == RenderMode::isosurface) {
        surface_events(s.anatomy_surfaces, lo, hi, anat_eye_inside, t, len, EventKind::anatomy,
                       anat_side, cubic, events, &n, count);
      } else if (dvr) {
        a_shown = !s.transfer_function.transparent_over(lo, hi);
      }
      if (s.labels && visible_structures_ && !mip) {
        if (!boundary_in_brick(anat_b)) {
          // No visible structure boundary in this brick: its cells are all inside or all
          // outside, as the brick is, without reading their corners.
          const uint32_t all = s.label_bricks->all[anat_b];
          for (int c = 0; c < 8; ++c) cb[c] = all;
          carry_known_structures(visible_structures_, all, t, &struct_inside, &struct_known, events,
                                 &n);
        } else {
          label_corners(*s.labels, *s.anatomy, anat.cell, cb);
          structure_events(cb, visible_structures_, a_p0, anat.d, t, len, &struct_inside,
                           &struct_known, events, &n, count);
        }
      }
    }

    // Dose and ultrasound isosurfaces, with gradients computed on the fly at each crossing,
    // and the ultrasound's cubic where its transfer function is not transparent.
    RayCubic u_cubic;
    bool have_u_cubic = false;
    for (DynamicGrid& g : dyn) {
      if (!g.active() || !(len > 0.0)) continue;
      count(&RayCounters::segments);
      const std::vector<IsoSurface>& surfaces = *g.surfaces;
      if (g.walker.skipping) {
        const size_t b = g.volume->bricks().index(g.walker.cell);
        for (size_t i = 0; i < surfaces.size(); ++i) {
          const int8_t known = side_without_solving(g.volume->bricks().lo[b],
                                                    g.volume->bricks().hi[b], surfaces[i].value);
          carry_known_side(&g.side[i], known, t, g.kind, i, events, &n);
        }
        continue;
      }
      g.volume->cell_corners(g.walker.cell.x, g.walker.cell.y, g.walker.cell.z, g.corners);
      count(&RayCounters::cells_loaded);
      float lo, hi;
      corner_range_scalar(g.corners, &lo, &hi);
      const glm::dvec3 p0 = g.walker.local(t);
      bool have = false;
      RayCubic f;
      if (g.transfer && !g.transfer->transparent_over(lo, hi)) {
        f = trilinear_along_ray(g.corners, p0, g.walker.d);
        have = have_u_cubic = true;
        u_cubic = f;
      }
      surface_events(
          surfaces, lo, hi, dyn_eye_inside[&g - dyn], t, len, g.kind, g.side,
          [&]() -> const RayCubic& {
            if (!have) f = trilinear_along_ray(g.corners, p0, g.walker.d);
            have = true;
            return f;
          },
          events, &n, count);
    }

    // Polygons whose hit lies in this segment (the first segment includes its start).
    while (next_poly < n_poly && (poly_t[next_poly] < t_end || t_end == INFINITY) &&
           poly_t[next_poly] >= t)
      events[n++] = {poly_t[next_poly], EventKind::polygon, poly_i[next_poly++], false};
    while (next_poly < n_poly && poly_t[next_poly] < t) ++next_poly;  // cannot occur; safety

    sort_events(events, n);

    // Composite in depth order, with DVR pieces between events.
    double cursor = t;
    // The sample of anatomy step k, whose middle is `mid`, when this segment knows it: the
    // one last taken, or from this segment's cell when the middle lies in it.
    auto known_step = [&](double k, double mid, DvrSample* m) {
      if (k != a_sampled_step) {
        if (!(mid >= t && mid < t_end)) return false;
        a_sampled_step = k;
        a_sample =
            a_shown ? dvr_sample(s, *table_, ac, anat.cell, anat.local(mid), anat.d) : DvrSample{};
      }
      *m = a_sample;
      return true;
    };
    // The same from the cell under the middle, wherever it lies.
    auto look_up_step = [&](double k) {
      const double mid = a_steps.mid(k);
      DvrSample m;
      if (known_step(k, mid, &m)) return m;
      const glm::dvec3 p = anat.o + anat.d * mid;
      const glm::ivec3 cell =
          glm::clamp(glm::ivec3(glm::floor(p)), glm::ivec3(0), glm::max(anat.dims - 2, 0));
      float c[8];
      s.anatomy->cell_corners(cell.x, cell.y, cell.z, c);
      float clo, chi;
      corner_range_scalar(c, &clo, &chi);
      a_sampled_step = k;
      a_sample = s.transfer_function.transparent_over(clo, chi)
                     ? DvrSample{}
                     : dvr_sample(s, *table_, c, cell, p - glm::dvec3(cell), anat.d);
      return a_sample;
    };
    // Composites the held pieces of a step with its sample.
    auto release_held = [&](const DvrSample& m) {
      if (held_length > 0.0 && m.extinction > 0.0f) {
        acc.add(a_steps.end(held_step), m.color,
                1.0f - std::exp(-m.extinction * float(held_length)));
        a_hold = a_steps.end(held_step);
        count(&RayCounters::dvr_pieces);
      }
      held_step = -1.0;
      held_length = 0.0;
    };
    // Anatomy and ultrasound media between events. Anatomy pieces end at its step boundaries
    // and take their step's sample (DvrSteps), so a step split at faces or events composes as
    // the whole step; in a segment whose own cell shows nothing, the steps whose middles lie
    // in it are passed over at once. The ultrasound is sampled once per its own step (at the
    // middle of that step's span in its cell), and pieces end at its step boundaries too.
    auto integrate_dvr = [&](double until) {
      const bool a_on = dvr && anat_active && len > 0.0;
      if (!a_on && !have_u_cubic) return;
      while (cursor < until && (acc.alpha < s.opacity_cutoff || cursor < a_hold)) {
        double piece_end = until, tag = 0.0, ku = 0.0, ka = -1.0;
        bool hold = false;
        glm::vec3 c(0.0f);
        float ext = 0.0f;
        if (a_on) {
          ka = anatomy_step_holding(cursor);
          const double mid = a_steps.mid(ka);
          DvrSample m;
          if (!a_shown && mid >= t && mid < t_end) {
            // This step and the next ones with middles here show nothing.
            if (held_step == ka) release_held(DvrSample{});
            const double next = a_steps.first_after(ka, t_end);
            piece_end = std::min(piece_end, a_steps.begin(next));
            a_sampled_step = next - 1.0;
            a_sample = DvrSample{};
          } else {
            piece_end = std::min(piece_end, a_steps.end(ka));
            const bool known = known_step(ka, mid, &m);
            hold = !known && !have_u_cubic;
            if (!hold) {
              if (!known) m = look_up_step(ka);
              if (held_step == ka) release_held(m);
              c = m.color;
              ext = m.extinction;
              tag = a_steps.end(ka);  // depth and knots at the step's end, as for the whole step
              if (ext > 0.0f) a_hold = tag;
            }
          }
        }
        if (have_u_cubic) {
          ku = step_index(cursor, us_origin, h_us);
          piece_end = std::min(piece_end, us_origin + (ku + 1.0) * h_us);
        }
        if (!(piece_end > cursor)) piece_end = until;  // rounding at a step boundary
        if (hold) {
          if (held_step != ka) release_held(DvrSample{});  // cannot happen: one step is held
          held_step = ka;
          held_length += piece_end - cursor;
        }
        if (have_u_cubic) {
          const double span_lo = std::max(us_origin + ku * h_us, us_cell_entry);
          const double span_hi = std::min(us_origin + (ku + 1.0) * h_us, dyn[1].walker.cell_exit());
          glm::vec3 cu;
          float eu;
          s.ultrasound_transfer.lookup(float(u_cubic(0.5 * (span_lo + span_hi) - t)), &cu, &eu);
          // Two media in one piece: extinctions add, colours mix by extinction.
          if (eu > 0.0f) {
            if (!(ext > 0.0f)) tag = piece_end;
            c = (c * ext + cu * eu) / (ext + eu);
            ext += eu;
          }
        }
        if (ext > 0.0f) {
          acc.add(tag, c, 1.0f - std::exp(-ext * float(piece_end - cursor)));
          count(&RayCounters::dvr_pieces);
        }
        cursor = piece_end;
      }
      cursor = std::max(cursor, until);
    };

    for (int e = 0; e < n && acc.alpha < s.opacity_cutoff; ++e) {
      const Event& ev = events[e];
      integrate_dvr(ev.t);
      if (held_step >= 0.0) release_held(look_up_step(held_step));  // before the event
      // The medium before the event may have made the ray opaque: the event is then hidden,
      // as every walk has it.
      if (!(acc.alpha < s.opacity_cutoff)) break;
      glm::vec3 color;
      float alpha;
      switch (ev.kind) {
        case EventKind::anatomy: {
          const IsoSurface& surf = s.anatomy_surfaces[ev.index];
          const ShadeTerms st = table_shading(*table_, *s.anatomy_normals, anat.cell,
                                              glm::clamp(anat.local(ev.t), 0.0, 1.0), ev.rising);
          color = lit(surf.color, st);
          alpha = surf.opacity;
          break;
        }
        case EventKind::structure: {
          const StructureStyle& st = s.structures[ev.index];
          const glm::dvec3 u = glm::clamp(anat.local(ev.t), 0.0, 1.0);
          float ind[8];
          for (int c = 0; c < 8; ++c) ind[c] = float((cb[c] >> ev.index) & 1u);
          color = lit(st.color, shade_gradient(s.lighting, anat_to_patient,
                                               trilinear_gradient(ind, u), ev.rising, dir));
          alpha = st.opacity;
          break;
        }
        case EventKind::dose:
        case EventKind::ultrasound: {
          const DynamicGrid& g = dyn[ev.kind == EventKind::dose ? 0 : 1];
          const IsoSurface& surf = (*g.surfaces)[ev.index];
          const glm::dvec3 u = glm::clamp(g.walker.local(ev.t), 0.0, 1.0);
          color = lit(surf.color, shade_gradient(s.lighting, g.to_patient,
                                                 trilinear_gradient(g.corners, u), ev.rising, dir));
          alpha = surf.opacity;
          break;
        }
        case EventKind::polygon:
        default:
          shade_polygon(s, *camera_, s.polygons[ev.index], ray, ev.t, &color, &alpha);
          break;
      }
      composite_event(acc, &result, count, ev.t, ev.kind, ev.index, color, alpha);
    }
    if (t_end != INFINITY) integrate_dvr(t_end);

    if (!grids_left) break;
    // Advance every grid whose boundary is here.
    const double tb = t_end;
    if (anat.next_boundary() <= tb) anat.advance();
    if (dyn[1].walker.next_boundary() <= tb) us_cell_entry = tb;
    for (DynamicGrid& g : dyn)
      if (g.walker.next_boundary() <= tb) g.walker.advance();
    t = tb;
  }

  acc.finish();
  if (mip) show_mip(s, mip_max, &result);
  return result;
}

template RayResult RayCaster::cast_impl<false>(const Ray&, RayCounters*) const;
template RayResult RayCaster::cast_impl<true>(const Ray&, RayCounters*) const;

}  // namespace vista
