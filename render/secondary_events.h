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

// The dose grid walks only where the anatomy walk has not yet turned the ray opaque: events are
// made a dose cell at a time when the anatomy asks for those nearer than its next crossing.
class SecondaryEvents {
 public:
  // For one ray: the polygons it meets, and the dose surfaces over [t_min, t_max] from
  // `dose_entry` (no dose brick that matters lies nearer).
  SecondaryEvents(const RenderScene& s, const Camera& camera, const Ray& ray, double t_min,
                  double t_max, double dose_entry);
  // Composites, in depth order, every event nearer than `before` (an anatomy event at the same
  // depth goes first, as in the general walk); false once the ray is opaque.
  template <bool kCount>
  bool composite_before(double before, Accumulator& acc, PixelResult* result, Tally<kCount>& count);

 private:
  // One step of the dose walk: the stretch to its next cell face, or its brick's exit.
  template <bool kCount>
  void dose_step(Tally<kCount>& count);

  struct Pending {
    double t;
    glm::vec3 color;
    float alpha;
    uint8_t index;
  };
  const RenderScene& s_;
  const Camera& camera_;
  const Ray& ray_;
  PolygonHits polygons_;
  int next_polygon_ = 0;
  GridWalker dose_;
  bool dose_left_ = false;  // the dose walk has stretches ahead
  bool eye_in_dose_ = false;
  double t_ = 0.0;  // where the dose walk stands
  glm::dmat3 dose_to_patient_{1.0};
  size_t dose_brick_ = SIZE_MAX;  // the brick last found to matter
  int8_t side_[kMaxDoseSurfaces] = {};
  float corners_[8] = {};  // of the dose cell last read, for the gradients at its crossings
  Pending pending_[kMaxCubicCrossings * kMaxDoseSurfaces];
  int head_ = 0, n_pending_ = 0;
};

// The same interface with nothing in it, for anatomy-only scenes: compiled out.
struct NoSecondaryEvents {
  NoSecondaryEvents(const RenderScene&, const Camera&, const Ray&, double, double, double) {}
  template <bool kCount>
  bool composite_before(double, Accumulator&, PixelResult*, Tally<kCount>&) {
    return true;
  }
};

}  // namespace vista::cast_detail
