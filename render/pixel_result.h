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

struct PixelResult {
  glm::vec3 color{0.0f};  // premultiplied
  float alpha = 0.0f;
  float depth = INFINITY;  // where accumulated opacity first reaches 0.5
  float mip_value = -INFINITY;
  // Hash of the sequence of surfaces and polygons the ray composited, in depth order: two
  // rays that met different surfaces differ even where their colours happen to agree.
  uint32_t surfaces = 0;
  int knot_count = 0;
  VisibilityKnot knots[kVisibilityKnots];
};

// Makes *p what a ray that met nothing returns, leaving its visibility knots as they are (none
// is read past knot_count): a third of the record, for the rays of tiles nothing lies in.
inline void set_missed(PixelResult* p) {
  p->color = glm::vec3(0.0f);
  p->alpha = 0.0f;
  p->depth = INFINITY;
  p->mip_value = -INFINITY;
  p->surfaces = 0;
  p->knot_count = 0;
}

// Folds one composited surface into a PixelResult::surfaces hash.
inline uint32_t add_surface(uint32_t hash, uint32_t surface_code) {
  return (hash ^ (surface_code + 1u)) * 0x9E3779B1u + 0x7F4A7C15u;
}

}  // namespace vista
