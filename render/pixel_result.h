// One ray's result: premultiplied colour, a depth, which surfaces it met, and a short
// visibility function for compositing lines after ray casting.
#pragma once

#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

namespace vista {

// Accumulated colour and opacity in front of depth t, recorded as the ray composites. Lines
// drawn later look up what lies in front of them.
struct VisibilityKnot {
  float t;
  float alpha;      // accumulated opacity up to and including t
  glm::vec3 color;  // accumulated premultiplied colour up to and including t
};
inline constexpr int kVisibilityKnots = 4;

// What a frame keeps of a ray, in 32 bytes: the lattice of a 640 x 512 frame is written and
// read back whole each frame, and at 112 bytes with its knots inline that traffic was 5 % of
// an isosurface frame (docs/performance.md, 2026-12-25). The knots live apart (VisibilityKnots),
// read only by line drawing.
struct PixelResult {
  glm::vec3 color{0.0f};  // premultiplied
  float alpha = 0.0f;
  float depth = INFINITY;  // where accumulated opacity first reaches 0.5
  float mip_value = -INFINITY;
  // Hash of the sequence of surfaces and polygons the ray composited, in depth order: two
  // rays that met different surfaces differ even where their colours happen to agree.
  uint32_t surfaces = 0;
  int16_t knot_count = 0;  // the visibility knots the ray recorded
  // Where a frame keeps them (store_knots): apart, in VisibilityKnots, or, for a ray whose one
  // knot is the record itself (its depth, alpha and colour: a ray that met one opaque surface,
  // most of an isosurface image's), nowhere else, so such a ray writes no second cache line.
  bool knots_apart = false;
};
static_assert(sizeof(PixelResult) == 32, "a lattice point is half a cache line");

// A ray's visibility knots, beside its PixelResult: only the first knot_count are written.
struct VisibilityKnots {
  VisibilityKnot knots[kVisibilityKnots];
};

// What one ray returns: its PixelResult and its knots together.
struct RayResult : PixelResult, VisibilityKnots {};

// Keeps the knots `ray_knots` of a ray cast into record *out as a frame keeps them: in the
// record where it holds them, else copied into `knots` (where given; else dropped).
inline void store_knots(const VisibilityKnots& ray_knots, PixelResult* out,
                        VisibilityKnots* knots) {
  const VisibilityKnot& first = ray_knots.knots[0];
  const bool in_record = out->knot_count == 1 && first.t == out->depth &&
                         first.alpha == out->alpha && first.color == out->color;
  out->knots_apart = out->knot_count > 0 && !in_record;
  if (out->knots_apart && knots)
    for (int k = 0; k < out->knot_count; ++k) knots->knots[k] = ray_knots.knots[k];
}
// The same for a whole RayResult, its record copied first.
inline void store_ray(const RayResult& r, PixelResult* out, VisibilityKnots* knots) {
  *out = r;
  store_knots(r, out, knots);
}

// Knot k (< p.knot_count) of a record a frame keeps, with `v` its knots kept apart.
inline VisibilityKnot knot_of(const PixelResult& p, const VisibilityKnots& v, int k) {
  return p.knots_apart ? v.knots[k] : VisibilityKnot{p.depth, p.alpha, p.color};
}

// Makes *p what a ray that met nothing returns: no knots, so none kept apart.
inline void set_missed(PixelResult* p) {
  p->color = glm::vec3(0.0f);
  p->alpha = 0.0f;
  p->depth = INFINITY;
  p->mip_value = -INFINITY;
  p->surfaces = 0;
  p->knot_count = 0;
  p->knots_apart = false;
}

// Folds one composited surface into a PixelResult::surfaces hash.
inline uint32_t add_surface(uint32_t hash, uint32_t surface_code) {
  return (hash ^ (surface_code + 1u)) * 0x9E3779B1u + 0x7F4A7C15u;
}

}  // namespace vista
