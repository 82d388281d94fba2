// The ray caster's walks for scenes that show anatomy alone: blocks, bricks and cells nested,
// each level walked only where its parent matters, with no other grid's faces to merge.
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "render/box_walk.h"
#include "render/dvr_sample_lanes.h"
#include "render/dvr_step_scan.h"
#include "render/grid_walker.h"
#include "render/ray_caster.h"
#include "render/ray_compositing.h"
#include "render/secondary_events.h"
#include "render/simd_minmax.h"

namespace vista {
using namespace cast_detail;

namespace {

constexpr int kBlockCells = RayCaster::kBlockCells;
constexpr int kBlock = kBlockCells / kBrickCells;  // bricks per block and axis

// The anatomy grid as the nested walks see it: the ray in index space, clipped to the grid.
struct AnatomyRay {
  IndexRay r;
  double t_in, t_out;
  double t_start;     // where the walk begins: t_in, or later where nothing before matters
  double t_end;       // where it ends: t_out, or sooner where nothing beyond matters
  glm::ivec3 cells;   // cells per axis
  glm::ivec3 bricks;  // bricks per axis
  glm::ivec3 blocks;  // blocks of bricks per axis
};

template <bool kCount>
void finish_anatomy_ray(const RenderVolume& grid, Tally<kCount>& count, AnatomyRay* out);

// False when the ray misses the grid's box within [t_min, t_max]; else counts it as entering.
template <bool kCount>
bool clip_to_anatomy(const RenderVolume& grid, const Ray& ray, double t_min, double t_max,
                     Tally<kCount>& count, AnatomyRay* out) {
  const glm::dmat4& T = grid.T_index_patient();
  const glm::dvec3 o(T * glm::dvec4(ray.origin, 1.0)), d(glm::dmat3(T) * ray.direction);
  GridWalker clip;  // the general walk's clipping, so both walks see the same stretch
  if (!clip.start(o, d, grid.geometry().dims, t_min, t_max)) return false;
  out->r.set(o, d);  // in place (IndexRay::set)
  out->t_in = out->t_start = clip.t_in;
  out->t_out = out->t_end = clip.t_out;
  finish_anatomy_ray(grid, count, out);
  return true;
}

// The rest of an AnatomyRay whose ray and clip are made.
template <bool kCount>
void finish_anatomy_ray(const RenderVolume& grid, Tally<kCount>& count, AnatomyRay* out) {
  out->cells = grid.geometry().dims - 1;
  out->bricks = grid.bricks().bricks;
  out->blocks = (grid.bricks().bricks + kBlock - 1) / kBlock;
  count(&RayCounters::rays_entering);
}

size_t linear(const glm::ivec3& c, const glm::ivec3& n) {
  return size_t(c.x) + size_t(n.x) * (size_t(c.y) + size_t(n.y) * size_t(c.z));
}

// The bricks of block B, and the cells of brick b, as index boxes (inclusive).
glm::ivec3 last_of(const glm::ivec3& box, int per, const glm::ivec3& count) {
  return glm::min(box * per + (per - 1), count - 1);
}

// Walks the bricks a ray crosses where the anatomy may change the pixel, block by block
// (`by_blocks`) or brick by brick: a block or brick anatomy_range_is_empty passes over goes to
// skipped(range, t, size, box) instead; brick(b, box, t, t_end) for the others. Either returns
// false to end the ray. With `shown`, a brick is passed over where no cell of it is shown
// (finer than its range, and one load; `skipped` is then not called for bricks). Blocks pay
// where a ray crosses much empty space; a ray that starts at its entry bound meets its first
// brick that matters within a few bricks, and blocks then cost more than they pass over.
template <bool kCount, class Skipped, class Brick>
void walk_active_bricks(const AnatomyRay& a, const RenderScene& s,
                        const std::vector<AnatomyRange>& block_ranges,
                        const glm::ivec3& block_count, const TransferMasks* shown, uint32_t visible,
                        bool by_blocks, Tally<kCount>& count, Skipped&& skipped, Brick&& brick) {
  const bool eye_inside = a.t_in <= 0.0;
  // Whether the box's range is passed over, counted as a brick test and maybe a skip.
  auto passed_over = [&](const AnatomyRange& range, double t) {
    count(&RayCounters::bricks_tested);
    if (!anatomy_range_is_empty(s, range, -INFINITY, visible, eye_inside && t == a.t_in))
      return false;
    count(&RayCounters::bricks_skipped);
    count(&RayCounters::segments);
    return true;
  };
  auto each_brick = [&](const glm::ivec3& bb, double t, double t_end) {
    if (!(t_end > t)) return true;
    const size_t b = linear(bb, a.bricks);
    if (shown) {
      count(&RayCounters::bricks_tested);
      if (shown->any(b)) return brick(b, bb, t, t_end);
      count(&RayCounters::bricks_skipped);
      count(&RayCounters::segments);
      return true;
    }
    const AnatomyRange range = brick_range(s, b);
    if (passed_over(range, t)) return skipped(range, t, kBrickCells, bb);
    return brick(b, bb, t, t_end);
  };
  if (!(a.t_end > a.t_start)) return;
  if (!by_blocks) {
    walk_boxes(a.r, kBrickCells, glm::ivec3(0), a.bricks - 1, a.t_start, a.t_end, each_brick);
    return;
  }
  walk_boxes(a.r, kBlockCells, glm::ivec3(0), a.blocks - 1, a.t_start, a.t_end,
             [&](const glm::ivec3& B, double t, double t_end) {
               if (!(t_end > t)) return true;
               const AnatomyRange& range = block_ranges[linear(B, block_count)];
               if (passed_over(range, t)) return skipped(range, t, kBlockCells, B);
               return walk_boxes(a.r, kBrickCells, B * kBlock, last_of(B, kBlock, a.bricks), t,
                                 t_end, each_brick);
             });
}

// Which of an active brick's cells a ray must visit: all, only the first (to carry a side),
// or none.
enum class BrickCells { all, first, none };

// The same, on to the cells of the active bricks: cell(brick, cell, t, t_end), with empty
// stretches left out, and of each active brick only the cells needed(brick, box, t, t_end)
// asks for.
template <bool kCount, class Skipped, class Needed, class Cell>
void walk_active_cells(const AnatomyRay& a, const RenderScene& s,
                       const std::vector<AnatomyRange>& block_ranges, const glm::ivec3& block_count,
                       uint32_t visible, bool by_blocks, Tally<kCount>& count, Skipped&& skipped,
                       Needed&& needed, Cell&& cell) {
  walk_active_bricks(a, s, block_ranges, block_count, nullptr, visible, by_blocks, count, skipped,
                     [&](size_t b, const glm::ivec3& bb, double t, double t_end) {
                       const BrickCells which = needed(b, bb, t, t_end);
                       if (which == BrickCells::none) return true;
                       bool go = true;
                       const bool walked =
                           walk_boxes(a.r, 1, bb * kBrickCells, last_of(bb, kBrickCells, a.cells),
                                      t, t_end, [&](const glm::ivec3& c, double t0, double t1) {
                                        if (!(t1 > t0)) return true;
                                        go = cell(b, c, t0, t1);
                                        return go && which == BrickCells::all;
                                      });
                       return walked || go;
                     });
}

// An anatomy surface's crossing at t in `cell` (u: where, local to it), lit from the shading
// table and composited.
template <bool kCount>
void composite_anatomy_crossing(const RenderScene& s, const ShadingTable& table, Accumulator& acc,
                                PixelResult* result, Tally<kCount>& count, double t,
                                const glm::ivec3& cell, const glm::dvec3& u, uint8_t index,
                                bool rising) {
  const IsoSurface& surf = s.anatomy_surfaces[index];
  composite_event(acc, result, count, t, EventKind::anatomy, index,
                  lit(surf.color, table_shading(table, *s.anatomy_normals, cell, u, rising)),
                  surf.opacity);
}

}  // namespace

template <bool kCount, bool kMerged>
[[gnu::flatten]] void RayCaster::cast_iso(const Ray& ray, Tally<kCount>& count, const Span* span,
                                          PixelResult* out, VisibilityKnots* knots) const {
  const RenderScene& s = *scene_;
  const RenderVolume& grid = *s.anatomy;
  PixelResult& result = *out;
  Accumulator acc(&result, knots);
  // Structures, the dose grid and polygons are the merged walk's alone.
  const uint32_t visible = kMerged && s.labels ? visible_structures_ : 0u;
  double t_min = 0.0, t_max = INFINITY;
  if (kMerged && cut_away_) cut_away_range(ray, &t_min, &t_max);
  using Secondary = std::conditional_t<kMerged, SecondaryEvents, NoSecondaryEvents>;
  Secondary others(s, *camera_, ray, t_min, t_max, kMerged ? dose_entry_.entry(ray) : 0.0);
  auto finish = [&] {
    others.composite_before(INFINITY, acc, &result, count);
    acc.finish();
  };
  // A ray no brick that matters projects onto is done before it is even clipped (most of
  // the image's rays: past the silhouette, or through the box's empty corners).
  const double entry = span ? span->entry : entry_.entry(ray);
  AnatomyRay a;
  if (entry == INFINITY) {
    finish();
    return;
  }
  if (span && span->index_ray && !kMerged) {
    a.r = *span->index_ray;
    a.t_in = a.t_start = span->t_in;
    a.t_out = a.t_end = span->t_out;
    finish_anatomy_ray(grid, count, &a);
  } else if (!clip_to_anatomy(grid, ray, t_min, t_max, count, &a)) {
    finish();
    return;
  }
  a.t_start = std::max(a.t_in, entry);
  a.t_end = std::min(a.t_out, span ? span->exit : entry_.exit(ray));
  const IndexRay& r = a.r;
  const bool eye_inside = a.t_in <= 0.0;
  const size_t n_surfaces = s.anatomy_surfaces.size();
  int8_t side[kMaxAnatomySurfaces] = {};  // carried from stretch to stretch; 0: not yet known
  if (span) side[0] = span->side;
  uint32_t struct_inside = 0, struct_known = 0;  // likewise for the structures
  Event events[kMaxCubicCrossings * (kMaxAnatomySurfaces + (kMerged ? kMaxStructures : 0))];
  const glm::dmat3 to_patient =
      kMerged ? glm::transpose(glm::dmat3(grid.T_index_patient())) : glm::dmat3(1.0);

  // Composites a stretch's crossings in depth order, after the other grids' and polygons' events
  // before each, shaded in `cell` (the stretch's first; `labels`, its corners' label bits, for
  // structures); false once the ray is opaque.
  auto composite = [&](int n, const glm::ivec3& cell, const uint32_t* labels) {
    sort_events(events, n);
    for (int e = 0; e < n; ++e) {
      const Event& ev = events[e];
      if (!others.composite_before(ev.t, acc, &result, count) || !(acc.alpha < s.opacity_cutoff))
        return false;
      const glm::dvec3 u = glm::clamp(r.at(ev.t) - glm::dvec3(cell), 0.0, 1.0);
      if (kMerged && ev.kind == EventKind::structure) {
        const StructureStyle& st = s.structures[ev.index];
        float ind[8];
        for (int c = 0; c < 8; ++c) ind[c] = float((labels[c] >> ev.index) & 1u);
        composite_event(
            acc, &result, count, ev.t, ev.kind, ev.index,
            lit(st.color, shade_gradient(s.lighting, to_patient, trilinear_gradient(ind, u),
                                         ev.rising, ray.direction)),
            st.opacity);
      } else {
        composite_anatomy_crossing(s, *table_, acc, &result, count, ev.t, cell, u, ev.index,
                                   ev.rising);
      }
    }
    return acc.alpha < s.opacity_cutoff;
  };
  // A box every surface stays on one side of: only a side flip at its entry face (rounding in
  // the previous stretch) is a crossing, shaded in the box's first cell.
  const uint32_t no_labels[8] = {};
  auto carry_box = [&](const AnatomyRange& range, double t, int size, const glm::ivec3& box) {
    int n = 0;
    for (size_t i = 0; i < n_surfaces; ++i)
      carry_known_side(&side[i],
                       side_without_solving(range.lo, range.hi, s.anatomy_surfaces[i].value), t,
                       EventKind::anatomy, i, events, &n);
    if (visible)
      carry_known_structures(visible, range.all, t, &struct_inside, &struct_known, events, &n);
    if (n == 0) return true;
    const glm::ivec3 lo = box * size, hi = glm::min(lo + (size - 1), a.cells - 1);
    return composite(n, box_at(r, t, 1, lo, hi), no_labels);
  };

  size_t solve_brick = SIZE_MAX;
  const uint64_t* solve_any = nullptr;
  uint64_t solve_union[8];
  // Two cells that no surface crosses and that share a corner lie on the same side of every
  // surface (the corner cannot be both >= and < an isovalue), so of a run of such cells only
  // the first, after a solved cell or at the start, can move a carried side. Likewise the
  // structures over a run of bricks without a visible structure's boundary.
  bool sides_settled = false, structures_settled = false;
  bool lanes_root = false;  // the cell visited is the lanes' stop cell, its root in *span
  auto cell_visit = [&](size_t b, const glm::ivec3& cell, double t, double t_end) {
    const double len = t_end - t;
    count(&RayCounters::segments);
    const int bit = CellMasks::cell_bit(cell);
    const bool at_eye = eye_inside && t == a.t_in;
    int n = 0;
    if (b != solve_brick) {  // the cells any surface may cross, once per brick visited
      solve_brick = b;
      solve_any = masks_->solve(b, 0);
      if (n_surfaces > 1) {
        masks_->solve_any(b, solve_union);
        solve_any = solve_union;
      }
    }
    if (!at_eye && !CellMasks::test(solve_any, bit)) {
      if (!sides_settled)
        for (size_t i = 0; i < n_surfaces; ++i)
          carry_known_side(&side[i], CellMasks::test(masks_->inside(b, i), bit) ? 1 : -1, t,
                           EventKind::anatomy, i, events, &n);
      sides_settled = true;
    } else if (!kMerged && lanes_root) {
      // The lanes solved this cell to the bit as surface_events would (one crossing).
      sides_settled = false;
      count(&RayCounters::cells_loaded);
      count(&RayCounters::cubics_solved);
      events[n++] = {span->first_root, EventKind::anatomy, 0, span->first_rising};
      side[0] = int8_t(-side[0]);
    } else {
      sides_settled = false;
      float c[8];
      grid.cell_corners(cell.x, cell.y, cell.z, c);
      count(&RayCounters::cells_loaded);
      float lo, hi;
      corner_range_scalar(c, &lo, &hi);
      RayCubic f;
      bool have = false;
      surface_events(
          s.anatomy_surfaces, lo, hi, at_eye, t, len, EventKind::anatomy, side,
          [&]() -> const RayCubic& {
            if (!have) f = trilinear_along_ray(c, r.at(t) - glm::dvec3(cell), r.d);
            have = true;
            return f;
          },
          events, &n, count);
    }
    uint32_t labels[8] = {};
    if (kMerged && visible) {
      if (!boundary_in_brick(b)) {
        // No visible structure's boundary in the brick: its cells are inside or outside each
        // as the brick is, without reading their labels.
        if (!structures_settled)
          carry_known_structures(visible, s.label_bricks->all[b], t, &struct_inside, &struct_known,
                                 events, &n);
        structures_settled = true;
      } else {
        structures_settled = false;
        label_corners(*s.labels, grid, cell, labels);
        structure_events(labels, visible, r.at(t) - glm::dvec3(cell), r.d, t, len, &struct_inside,
                         &struct_known, events, &n, count);
      }
    }
    return n == 0 || composite(n, cell, labels);
  };

  if (!kMerged && span && span->first_cell_known && a.t_end > a.t_start) {
    // The walk's first cell is known (iso_skip_lanes): visited here as the walk would visit it,
    // over the stretch walk_boxes would give it, without the bricks' walk around it; the walk
    // then goes on from its far face.
    const glm::ivec3 c = span->first_cell;
    const double t_exit = cell_exit(r, c, a.t_start, a.t_end);
    if (t_exit > a.t_start) {
      lanes_root = span->first_root_known;
      const bool go = cell_visit(linear(c / kBrickCells, a.bricks), c, a.t_start, t_exit);
      lanes_root = false;
      if (!go) {
        finish();
        return;
      }
      a.t_start = t_exit;
    }
  }
  // An active brick whose cells along the ray hold none any surface may cross (nor a visible
  // structure's boundary) is passed over, but for its first cell where a side is still to be
  // carried (cell_visit does the same for each of its cells). The eye's cell is always solved.
  const RayColumns columns(r, kBrickCells, a.cells, std::max(std::abs(a.t_in), std::abs(a.t_out)));
  auto cells_needed = [&](size_t b, const glm::ivec3& bb, double t, double t_end) {
    if (eye_inside && t == a.t_in) return BrickCells::all;
    if (kMerged && visible && boundary_in_brick(b)) return BrickCells::all;
    if (masks_->solve_columns(b, columns.along()) & columns.in(bb, t, t_end).bits())
      return BrickCells::all;
    count(&RayCounters::bricks_skipped);
    return sides_settled && (!visible || structures_settled) ? BrickCells::none : BrickCells::first;
  };

  walk_active_cells(a, s, macro_.range, macro_.count, visible, !entry_.enabled(), count, carry_box,
                    cells_needed, cell_visit);
  finish();
}

template <bool kCount, bool kMerged>
[[gnu::flatten]] void RayCaster::cast_dvr(const Ray& ray, Tally<kCount>& count, const Span* span,
                                          PixelResult* out, VisibilityKnots* knots) const {
  const RenderScene& s = *scene_;
  const RenderVolume& grid = *s.anatomy;
  PixelResult& result = *out;
  Accumulator acc(&result, knots);
  // The merged walk's structures, dose surfaces and polygons come from their own walks.
  double t_min = 0.0, t_max = INFINITY;
  if (kMerged && cut_away_) cut_away_range(ray, &t_min, &t_max);
  using Secondary = std::conditional_t<kMerged, SecondaryEvents, NoSecondaryEvents>;
  Secondary others(s, *camera_, ray, t_min, t_max, kMerged ? dose_entry_.entry(ray) : 0.0,
                   kMerged ? visible_structures_ : 0u,
                   kMerged && visible_structures_ ? structure_entry_.entry(ray) : 0.0);
  auto finish = [&] {
    others.composite_before(INFINITY, acc, &result, count);
    acc.finish();
  };
  const double entry = span ? span->entry : entry_.entry(ray);  // as for the isosurface
  AnatomyRay a;
  if (entry == INFINITY || !clip_to_anatomy(grid, ray, t_min, t_max, count, &a)) {
    finish();
    return;
  }
  a.t_start = std::max(a.t_in, entry);
  a.t_end = std::min(a.t_out, span ? span->exit : entry_.exit(ray));
  const IndexRay& r = a.r;
  const DvrSteps steps{a.t_in, a.t_out, s.dvr_step_mm};
  // The first step whose middle no brick has held yet: bricks come in order along the ray, so
  // the next brick's first step is this one or a few on, found without a division.
  double next_step = 0.0;
  // No cell walk: each active brick's stretch takes the samples of the steps whose middles it
  // holds, each from the cell under it, skipped unread where the masks say transparent. The
  // steps are scanned for shown cells in SIMD lanes first, so the transparent ones (most of a
  // brick's) cost no branch each.
  DvrStepRun run{steps.t_in, steps.t_out, steps.h, {r.o.x, r.o.y, r.o.z}, {r.d.x, r.d.y, r.d.z},
                 {},         {},          nullptr};
  const DvrSampleSource samples{&grid, &s.transfer_function,
                                s.mode == RenderMode::dvr_shaded ? s.anatomy_normals : nullptr,
                                table_.get()};
  // The shown steps wait in a queue, across bricks (a brick shows only one or two), and are
  // sampled a batch at a time in lanes, then composited in order. So the walk may go a few
  // shown steps past where the ray turns opaque, never compositing them.
  DvrQueuedStep queue[kDvrSampleBatch];
  int queued = 0;
  auto drain = [&] {
    DvrSampleBatch batch;
    sample_dvr_steps(samples, run, queue, queued, &batch);
    count(&RayCounters::cells_loaded, queued);
    const int n = queued;
    queued = 0;
    // The nearest event the other walks hold, or a bound on it: steps before it composite
    // whole, with no call to them.
    const double last_end = steps.end(queue[n - 1].k);
    double next = kMerged ? others.next_event(last_end, count) : INFINITY;
    for (int j = 0; j < n; ++j) {
      const double k = queue[j].k, begin = steps.begin(k), end = steps.end(k);
      const bool events = kMerged && !(next > end);
      // The other walks' events up to the step's start, those at it included.
      if (events && !others.composite_before(begin, acc, &result, count, true)) return false;
      const float extinction = batch.extinction[j];
      const glm::vec3 color{batch.r[j], batch.g[j], batch.b[j]};
      // A step an event falls in is composited in pieces, one each side, as the general walk
      // does; a ray turned opaque by a piece is still composited to the step's end.
      double from = begin;
      if (events && extinction > 0.0f)
        for (double at; acc.alpha < s.opacity_cutoff && (at = others.next_event(end, count)) < end;
             from = at) {
          acc.add(end, color, 1.0f - std::exp(-extinction * float(at - from)));
          count(&RayCounters::dvr_pieces);
          others.composite_before(at, acc, &result, count, true);
        }
      if (events) next = others.next_event(last_end, count);
      if (!(extinction > 0.0f)) continue;
      acc.add(end, color, 1.0f - std::exp(-extinction * float(end - from)));
      count(&RayCounters::dvr_pieces);
      if (!(acc.alpha < s.opacity_cutoff)) return false;
    }
    return true;
  };
  auto brick_visit = [&](size_t b, const glm::ivec3& bb, double t, double t_end) {
    const uint64_t* shown = transfer_masks_->cells(b);
    const glm::ivec3 lo = bb * kBrickCells, hi = last_of(bb, kBrickCells, a.cells);
    for (int axis = 0; axis < 3; ++axis) run.lo[axis] = lo[axis], run.hi[axis] = hi[axis];
    run.shown = shown;
    if (steps.mid(next_step) < t) next_step = steps.first_after(next_step, t);
    for (;;) {
      uint8_t offsets[kDvrStepScan];
      uint16_t cells[kDvrStepScan];
      int n_shown = 0;
      const int n = scan_dvr_steps(run, next_step, t_end, offsets, cells, &n_shown);
      count(&RayCounters::segments, n);
      for (int j = 0; j < n_shown; ++j) {
        const int bit = cells[j];
        queue[queued++] = {next_step + offsets[j],
                           {lo.x + (bit & 7), lo.y + ((bit >> 3) & 7), lo.z + (bit >> 6)}};
        if (queued == kDvrSampleBatch && !drain()) return false;
      }
      next_step += double(n);
      if (n < kDvrStepScan) return true;
    }
  };
  walk_active_bricks(
      a, s, macro_.range, macro_.count, transfer_masks_, 0u, !entry_.enabled(), count,
      [](const AnatomyRange&, double, int, const glm::ivec3&) { return true; }, brick_visit);
  if (queued > 0 && acc.alpha < s.opacity_cutoff) drain();
  finish();
}

namespace {
// Where the last ray a thread cast through the MIP walk found its maximum (patient space): a
// neighbour's, usually, since a thread casts a tile's rays in turn. Plain data, so reading it
// costs no initialisation guard.
struct MipHint {
  double p[3];
  bool valid;
};
thread_local MipHint mip_hint = {{0.0, 0.0, 0.0}, false};
// The hint each image column's last ray left, and its row: a ray's neighbour in the row above
// (cast by the same thread, which casts a region's rows in turn) passes nearer its maximum than
// the last ray cast, at the other end of the row before. Any point serves as a hint (the floor
// is the value where the ray passes nearest it), so float is enough. Plain data, zeroed.
constexpr int kHintColumns = 4096;
struct ColumnHint {
  float p[3];
  int row_plus_one;  // 0: none
};
thread_local ColumnHint mip_column_hints[kHintColumns];

bool in_hint_columns(const Ray& ray) {
  return ray.pixel.x >= 0.0 && ray.pixel.x < kHintColumns && ray.pixel.y >= 0.0 &&
         ray.pixel.y < 1e9;  // NaN: a ray made otherwise
}
// The hint for a ray: its column's, from a row at most 8 above, else the last ray's.
MipHint hint_for(const Ray& ray) {
  if (in_hint_columns(ray)) {
    const ColumnHint& h = mip_column_hints[int(ray.pixel.x)];
    const int r = int(ray.pixel.y) + 1;
    if (h.row_plus_one != 0 && h.row_plus_one < r && h.row_plus_one >= r - 8)
      return {{h.p[0], h.p[1], h.p[2]}, true};
  }
  return mip_hint;
}
void keep_hint(const Ray& ray, const glm::dvec3& p) {
  mip_hint = {{p.x, p.y, p.z}, true};
  if (in_hint_columns(ray))
    mip_column_hints[int(ray.pixel.x)] = {{float(p.x), float(p.y), float(p.z)},
                                          int(ray.pixel.y) + 1};
}
}  // namespace

template <bool kCount>
[[gnu::flatten]] void RayCaster::cast_anatomy_mip(const Ray& ray, Tally<kCount>& count,
                                                  PixelResult* out) const {
  const RenderScene& s = *scene_;
  const RenderVolume& grid = *s.anatomy;
  PixelResult& result = *out;
  double t_min = 0.0, t_max = INFINITY;
  if (cut_away_) cut_away_range(ray, &t_min, &t_max);
  AnatomyRay a;
  if (!clip_to_anatomy(grid, ray, t_min, t_max, count, &a)) return;
  const IndexRay& r = a.r;
  const BrickGrid& bricks = grid.bricks();
  double mip_max = -INFINITY, t_at_max = a.t_in;

  // The maximum is the same in any order, so blocks go highest first: once the ray's maximum
  // is near, every block, brick and cell whose range lies below it is passed over unread.
  struct Stretch {
    glm::ivec3 block;
    double t0, t1;
    float hi;
  };
  constexpr int kStretches = 128;
  Stretch stretches[kStretches];
  int n_stretches = 0;

  // For 16-bit voxels, the largest whole number at or below the maximum: a cell whose corners
  // are all at or below it cannot raise the maximum.
  const bool u16 = grid.holds_u16();
  int whole_max = -1;
  auto set_max = [&](double m) {
    mip_max = m;
    whole_max = m >= 65535.0 ? 65535 : (m >= 0.0 ? int(m) : -1);
  };
  auto raise = [&](double m, double at) {
    set_max(m);
    t_at_max = at;
  };
  // The columns along the axis the ray travels most: the ray's cells in a brick lie within
  // RayColumns.
  const MipColumns* columns = u16 ? mip_columns_ : nullptr;
  const RayColumns ray_columns(r, kBrickCells, a.cells,
                               std::max(std::abs(a.t_in), std::abs(a.t_out)));
  auto columns_below = [&](size_t b, const glm::ivec3& bb, double t, double t_end) {
    const uint16_t* col = columns->along(b, ray_columns.along());
    const BrickColumns span = ray_columns.in(bb, t, t_end);
    int m = 0;
    for (int v = span.first[1]; v <= span.last[1]; ++v)
      for (int u = span.first[0]; u <= span.last[0]; ++u)
        m = std::max(m, int(col[u + kBrickCells * v]));
    return m <= whole_max;
  };
  auto walk_block = [&](const Stretch& st) {
    walk_boxes(
        r, kBrickCells, st.block * kBlock, last_of(st.block, kBlock, a.bricks), st.t0, st.t1,
        [&](const glm::ivec3& bb, double t, double t_end) {
          if (!(t_end > t)) return true;
          const size_t b = linear(bb, a.bricks);
          count(&RayCounters::bricks_tested);
          if (double(bricks.hi[b]) <= mip_max || (columns && columns_below(b, bb, t, t_end))) {
            count(&RayCounters::bricks_skipped);
            count(&RayCounters::segments);
            return true;
          }
          const glm::ivec3 first = bb * kBrickCells;
          const uint16_t* block = u16 ? grid.brick_block16(bb) : nullptr;
          walk_boxes(r, 1, first, last_of(bb, kBrickCells, a.cells), t, t_end,
                     [&](const glm::ivec3& cell, double t0, double t1) {
                       const double len = t1 - t0;
                       if (!(len > 0.0)) return true;
                       count(&RayCounters::segments);
                       count(&RayCounters::cells_loaded);
                       // A trilinear cell stays within its corners' range.
                       if (u16 && int(RenderVolume::block_cell_max_u16(
                                      block, cell.x - first.x, cell.y - first.y,
                                      cell.z - first.z)) <= whole_max)
                         return true;
                       float c[8];
                       grid.cell_corners(cell.x, cell.y, cell.z, c);
                       float lo, hi;
                       corner_range_scalar(c, &lo, &hi);
                       if (double(hi) <= mip_max) return true;
                       const RayCubic f = trilinear_along_ray(c, r.at(t0) - glm::dvec3(cell), r.d);
                       if (ray_cubic_stays_below(f, len, mip_max)) return true;
                       double at;
                       const double m = ray_cubic_max(f, len, &at);
                       if (m > mip_max) raise(m, t0 + at);
                       count(&RayCounters::cubics_solved);
                       return true;
                     });
          return true;
        });
  };
  // Highest first among the gathered blocks that may still raise the maximum: sorted once (the
  // maximum only rises, so the first at or below it ends the walk).
  auto drain = [&] {
    for (int i = 1; i < n_stretches; ++i)
      for (int j = i; j > 0 && stretches[j].hi > stretches[j - 1].hi; --j)
        std::swap(stretches[j], stretches[j - 1]);
    for (int i = 0; i < n_stretches; ++i) {
      if (!(double(stretches[i].hi) > mip_max)) break;
      walk_block(stretches[i]);
    }
    n_stretches = 0;
  };
  auto walk = [&] {
    walk_boxes(r, kBlockCells, glm::ivec3(0), a.blocks - 1, a.t_in, a.t_out,
               [&](const glm::ivec3& B, double t, double t_end) {
                 if (!(t_end > t)) return true;
                 count(&RayCounters::bricks_tested);
                 count(&RayCounters::segments);
                 const float hi = macro_.range[linear(B, macro_.count)].hi;
                 if (n_stretches == kStretches) drain();  // a very long ray: in portions
                 stretches[n_stretches++] = {B, t, t_end, hi};
                 return true;
               });
    drain();
  };

  // A floor from a neighbour: the interpolant where this ray passes nearest the point the
  // neighbour's maximum was found is a value this ray reaches, so whatever lies below it
  // cannot hold the maximum and is passed over from the start. The floor sits a margin below
  // that value, far beyond the rounding of the cubics, so the cell that holds the maximum is
  // never passed over and the result, to the bit, does not depend on the order rays are cast
  // in (thread counts and region sizes give the same image).
  double floor = -INFINITY;
  if (const MipHint from = hint_for(ray); from.valid) {
    const glm::dvec3 hint(from.p[0], from.p[1], from.p[2]);
    const double t = std::clamp(
        glm::dot(hint - ray.origin, ray.direction) / glm::dot(ray.direction, ray.direction), a.t_in,
        a.t_out);
    // The value's float rounding (6e-8 of it) lies well inside the margin.
    float v;
    if (grid.sample(ray.origin + ray.direction * t, &v) && std::isfinite(v))
      floor = double(v) - 1e-6 * (std::abs(double(v)) + 1.0);
  }
  set_max(floor);
  walk();
  // Nothing rose above the floor (only if the volume's values are too large for the margin):
  // again without it.
  if (mip_max == floor && floor > -INFINITY) {
    set_max(-INFINITY);
    walk();
  }
  if (mip_max > -INFINITY) keep_hint(ray, ray.origin + ray.direction * t_at_max);

  show_mip(s, mip_max, &result);
}

template <bool kCount>
bool RayCaster::cast_lanes_hit(const Ray& ray, const Span& span, RayCounters* counters,
                               PixelResult* out, VisibilityKnots* knots) const {
  const RenderScene& s = *scene_;
  const glm::ivec3 c = span.first_cell;
  // cast_iso solves the cell only where the surface may cross it; the lanes did not look.
  if (!CellMasks::test(masks_->solve(linear(c / kBrickCells, s.anatomy->bricks().bricks), 0),
                       CellMasks::cell_bit(c)))
    return false;
  if (!finite_ray(ray)) return false;
  Tally<kCount> count{counters};
  count(&RayCounters::rays);
  count(&RayCounters::rays_entering);
  count(&RayCounters::segments);
  count(&RayCounters::cells_loaded);
  count(&RayCounters::cubics_solved);
  set_missed(out);
  Accumulator acc(out, knots);
  const double t = span.first_root;
  const glm::dvec3 u = glm::clamp(span.index_ray->at(t) - glm::dvec3(c), 0.0, 1.0);
  composite_anatomy_crossing(s, *table_, acc, out, count, t, c, u, 0, span.first_rising);
  acc.finish();
  return true;
}

template bool RayCaster::cast_lanes_hit<false>(const Ray&, const Span&, RayCounters*, PixelResult*,
                                               VisibilityKnots*) const;
template bool RayCaster::cast_lanes_hit<true>(const Ray&, const Span&, RayCounters*, PixelResult*,
                                              VisibilityKnots*) const;
template void RayCaster::cast_iso<false, false>(const Ray&, Tally<false>&, const Span*,
                                                PixelResult*, VisibilityKnots*) const;
template void RayCaster::cast_iso<true, false>(const Ray&, Tally<true>&, const Span*, PixelResult*,
                                               VisibilityKnots*) const;
template void RayCaster::cast_iso<false, true>(const Ray&, Tally<false>&, const Span*, PixelResult*,
                                               VisibilityKnots*) const;
template void RayCaster::cast_iso<true, true>(const Ray&, Tally<true>&, const Span*, PixelResult*,
                                              VisibilityKnots*) const;
template void RayCaster::cast_dvr<false, false>(const Ray&, Tally<false>&, const Span*,
                                                PixelResult*, VisibilityKnots*) const;
template void RayCaster::cast_dvr<true, false>(const Ray&, Tally<true>&, const Span*, PixelResult*,
                                               VisibilityKnots*) const;
template void RayCaster::cast_dvr<false, true>(const Ray&, Tally<false>&, const Span*, PixelResult*,
                                               VisibilityKnots*) const;
template void RayCaster::cast_dvr<true, true>(const Ray&, Tally<true>&, const Span*, PixelResult*,
                                              VisibilityKnots*) const;
template void RayCaster::cast_anatomy_mip<false>(const Ray&, Tally<false>&, PixelResult*) const;
template void RayCaster::cast_anatomy_mip<true>(const Ray&, Tally<true>&, PixelResult*) const;

}  // namespace vista
