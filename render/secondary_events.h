// The events of an isosurface ray besides the anatomy grid's: dose isosurface crossings from the
// dose grid's own walk and polygon hits, made in depth order only as far as the anatomy walk asks.
#pragma once

#include <cstdint>

#include "render/grid_walker.h"
#include "render/ray_compositing.h"

namespace vista::cast_detail {

// A polygon's colour and opacity where the ray meets it at t: lit, or for the cut plane the
// anatomy in its window, the ultrasound over it and the dose isocontours.
void shade_polygon(const RenderScene& s, const Camera& camera, const Polygon& poly, const Ray& ray,
                   double t, glm::vec3* color, float* alpha);

// The polygons a ray meets ahead of its origin, nearest first.
struct PolygonHits {
  double t[kMaxPolygons];
  uint8_t index[kMaxPolygons];
  int n = 0;
  void find(const RenderScene& s, const Ray& ray);
};

// Composites an event's colour and opacity and records its surface in the pixel.
template <bool kCount>
void composite_event(Accumulator& acc, PixelResult* result, Tally<kCount>& count, double t,
                     EventKind kind, uint8_t index, const glm::vec3& color, float alpha) {
  acc.add(t, color, alpha);
  if (!(alpha > 0.0f)) return;
  result->surfaces = add_surface(result->surfaces, uint32_t(kind) << 8 | index);
  count(&RayCounters::hits);
  if (alpha < 1.0f) count(&RayCounters::translucent);
}

// Crossings made by one grid's own walk, a cell at a time, shaded as they are made and held
// until composited, nearest first; at most kMaxPending from one cell.
template <int kMaxPending>
struct EventWalk {
  struct Pending {
    double t;
    glm::vec3 color;
    float alpha;
    uint8_t index;
  };
  GridWalker walker;
  bool left = false;  // stretches ahead
  double t = 0.0;     // where the walk stands
  glm::dmat3 to_patient{1.0};
  size_t brick = SIZE_MAX;  // the brick last found to matter
  Pending pending[kMaxPending];
  int head = 0, n = 0;
  // Whether the walk must go on before its nearest crossing ahead of `before` is known.
  bool must_step(double before, bool through) const {
    return head == n && left && (t < before || (through && t == before));
  }
  double front_t() const { return head < n ? pending[head].t : INFINITY; }
  // Starts on a grid, over [t_min, t_max] of the ray.
  void start(const RenderVolume& grid, const Ray& ray, double t_min, double t_max) {
    const glm::dmat4& T = grid.T_index_patient();
    left = walker.start(glm::dvec3(T * glm::dvec4(ray.origin, 1.0)), glm::dmat3(T) * ray.direction,
                        grid.geometry().dims, t_min, t_max);
    to_patient = glm::transpose(glm::dmat3(T));
  }
};

// The dose grid walks only where the anatomy walk has not yet turned the ray opaque: events are
// made a dose cell at a time when the anatomy asks for those nearer than its next crossing.
// Structures (for walks that do not read the anatomy's cells) walk the label volume the same
// way, cell by cell only in bricks with a visible structure's boundary.
class SecondaryEvents {
 public:
  // For one ray: the polygons it meets, the dose surfaces over [t_min, t_max] from
  // `dose_entry` (no dose brick that matters lies nearer), and the structures in `structures`
  // from `structure_entry` (likewise for the bricks a visible boundary passes through).
  SecondaryEvents(const RenderScene& s, const Camera& camera, const Ray& ray, double t_min,
                  double t_max, double dose_entry, uint32_t structures = 0u,
                  double structure_entry = 0.0);
  // Composites, in depth order, every event nearer than `before` (an anatomy event at the same
  // depth goes first, as in the general walk), with `through` those at `before` too; false once
  // the ray is opaque.
  template <bool kCount>
  bool composite_before(double before, Accumulator& acc, PixelResult* result, Tally<kCount>& count,
                        bool through = false);
  // The depth of the nearest event not yet composited (INFINITY when none), the walks taken on
  // only as far as `limit`: beyond it the answer is any depth past `limit`.
  template <bool kCount>
  double next_event(double limit, Tally<kCount>& count);

 private:
  // One step of a walk: the stretch to its next cell face, or its brick's exit.
  template <bool kCount>
  void dose_step(Tally<kCount>& count);
  template <bool kCount>
  void structure_step(Tally<kCount>& count);
  // Takes the walks on until each one's nearest crossing before `before` is known.
  template <bool kCount>
  void step_until_known(double before, bool through, Tally<kCount>& count) {
    for (;;) {
      if (structures_.must_step(before, through))
        structure_step(count);
      else if (dose_.must_step(before, through))
        dose_step(count);
      else
        return;
    }
  }

  const RenderScene& s_;
  const Camera& camera_;
  const Ray& ray_;
  PolygonHits polygons_;
  int next_polygon_ = 0;
  EventWalk<kMaxCubicCrossings * kMaxDoseSurfaces> dose_;
  // Every structure may flip at a brick face, and each boundary may be crossed several times.
  EventWalk<kMaxCubicCrossings * kMaxStructures> structures_;
  uint32_t visible_ = 0u;  // the structures walked
  bool eye_in_dose_ = false;
  int8_t dose_side_[kMaxDoseSurfaces] = {};
  uint32_t struct_inside_ = 0u, struct_known_ = 0u;
  float corners_[8] = {};  // of the dose cell last read, for the gradients at its crossings
};

// The same interface with nothing in it, for anatomy-only scenes: compiled out.
struct NoSecondaryEvents {
  NoSecondaryEvents(const RenderScene&, const Camera&, const Ray&, double, double, double,
                    uint32_t = 0u, double = 0.0) {}
  template <bool kCount>
  bool composite_before(double, Accumulator&, PixelResult*, Tally<kCount>&, bool = false) {
    return true;
  }
  template <bool kCount>
  double next_event(double, Tally<kCount>&) {
    return INFINITY;
  }
};

}  // namespace vista::cast_detail
