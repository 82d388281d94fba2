// What every variant of the ray caster shares: surface events, front-to-back compositing with
// visibility knots, carried sides, brick emptiness and table shading at an anatomy crossing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "render/cell_masks.h"
#include "render/pixel_result.h"
#include "render/ray_caster.h"
#include "render/ray_counters.h"
#include "render/render_scene.h"
#include "render/trilinear.h"

namespace vista::cast_detail {

// A ray's counters, added to the caller's on every return; compiled out of timed frames.
template <bool kCount>
struct Tally {
  RayCounters* to;
  RayCounters mine{};
  void operator()(int64_t RayCounters::*field, int64_t k = 1) {
    if constexpr (kCount) mine.*field += k;
  }
  ~Tally() {
    if constexpr (kCount) to->add(mine);
  }
};

// Ultrasound last: a pixel's surface codes (kind << 8 | index) keep their values.
enum class EventKind : uint8_t { anatomy, structure, dose, polygon, ultrasound };

struct Event {
  double t;
  EventKind kind;
  uint8_t index;
  bool rising;  // the ray moves towards higher values through the surface
};

// Upper bound on crossings in one segment: three per surface plus every polygon.
inline constexpr int kMaxEvents = kMaxCubicCrossings * (kMaxAnatomySurfaces + kMaxStructures +
                                                        kMaxDoseSurfaces + kMaxUltrasoundSurfaces) +
                                  kMaxPolygons;

// Moves a surface's carried side to `known` for a stretch solved without its cubic; a flip
// means the crossing lay exactly on the face where the stretch begins, at t.
inline void carry_known_side(int8_t* side, int8_t known, double t, EventKind kind, size_t index,
                             Event* events, int* n) {
  if (*side != 0 && *side != known) events[(*n)++] = {t, kind, uint8_t(index), known > 0};
  *side = known;
}

struct Accumulator {
  glm::vec3 color{0.0f};
  float alpha = 0.0f;
  float last_knot_alpha = 0.0f;
  PixelResult* out;
  VisibilityKnots* knots;  // where the knots go: the caller's, beside `out`
  Accumulator(PixelResult* result, VisibilityKnots* result_knots)
      : out(result), knots(result_knots) {}
  // Puts the composited colour and opacity into the result.
  void finish() const {
    out->color = color;
    out->alpha = alpha;
  }

  void add(double t, const glm::vec3& c, float a) {
    if (!(a > 0.0f)) return;
    const float w = (1.0f - alpha) * a;
    color += w * c;
    alpha += w;
    if (out->depth == INFINITY && alpha >= 0.5f) out->depth = float(t);
    // Knots where visibility has changed noticeably; when full, the last one follows along.
    if (alpha - last_knot_alpha >= 0.02f) {
      int k = out->knot_count < kVisibilityKnots ? out->knot_count++ : kVisibilityKnots - 1;
      knots->knots[k] = {float(t), alpha, color};
      last_knot_alpha = alpha;
    }
  }
};

// A ray the walks can take: a non-finite origin or direction shows nothing.
inline bool finite_ray(const Ray& ray) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(ray.origin[a]) || !std::isfinite(ray.direction[a])) return false;
  return true;
}

inline void sort_events(Event* e, int n) {
  // Insertion sort: n is small, and equal depths keep their detection order.
  for (int i = 1; i < n; ++i) {
    Event x = e[i];
    int j = i - 1;
    while (j >= 0 && e[j].t > x.t) {
      e[j + 1] = e[j];
      --j;
    }
    e[j + 1] = x;
  }
}

// The same for structures: those in `mask` lie wholly inside (their bit set in `all`) or
// wholly outside over a stretch starting at t; a carried side that differs is a crossing there.
inline void carry_known_structures(uint32_t mask, uint32_t all, double t, uint32_t* inside,
                                   uint32_t* known, Event* events, int* n) {
  uint32_t flipped = (mask & *known) & (*inside ^ all);
  while (flipped) {
    const int k = __builtin_ctz(flipped);
    flipped &= flipped - 1;
    events[(*n)++] = {t, EventKind::structure, uint8_t(k), ((all >> k) & 1u) != 0};
  }
  *inside = (*inside & ~mask) | (all & mask);
  *known |= mask;
}

// The label bits at the eight corners of an anatomy cell.
inline void label_corners(const LabelVolume& labels, const RenderVolume& grid,
                          const glm::ivec3& cell, uint32_t out[8]) {
  const uint32_t* bits = labels.bits.data() + grid.offset(cell.x, cell.y, cell.z);
  const int64_t sy = grid.geometry().dims.x, sz = sy * grid.geometry().dims.y;
  for (int c = 0; c < 8; ++c) out[c] = bits[(c & 1) + ((c >> 1) & 1) * sy + ((c >> 2) & 1) * sz];
}

// Shading from a gradient computed on the fly (dose, structures): the normal faces the eye.
inline ShadeTerms shade_gradient(const Lighting& lighting, const glm::dmat3& to_patient,
                                 const glm::dvec3& grad_index, bool rising, const glm::dvec3& dir) {
  glm::dvec3 g = to_patient * grad_index;
  const double len = glm::length(g);
  const glm::dvec3 n = (len > 0.0 && std::isfinite(len)) ? (rising ? -g : g) / len : -dir;
  return shade(lighting, n, dir);
}

// Each isosurface's crossings of a cell over [t, t + len], from its corners' range lo..hi: the
// cubic along the ray (cubic(), made on first need) is solved only for a surface the range
// straddles, and the others' sides are carried. `eye`: the ray starts at the eye inside the
// grid, where a side not yet known is not taken from the range.
template <bool kCount, class Cubic>
inline void surface_events(const std::vector<IsoSurface>& surfaces, float lo, float hi, bool eye,
                           double t, double len, EventKind kind, int8_t* side, Cubic&& cubic,
                           Event* events, int* n, Tally<kCount>& count) {
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const float iso = surfaces[i].value;
    if (const int8_t known = side_without_solving(lo, hi, iso, eye && side[i] == 0)) {
      carry_known_side(&side[i], known, t, kind, i, events, n);
      continue;
    }
    const RayCubic& f = cubic();
    double roots[kMaxCubicCrossings];
    const int m = ray_cubic_crossings(f, iso, len, &side[i], roots,
                                      crossing_tolerance(std::max(-lo, hi), iso));
    count(&RayCounters::cubics_solved);
    for (int q = 0; q < m; ++q)
      events[(*n)++] = {t + roots[q], kind, uint8_t(i), f.derivative(roots[q]) > 0};
  }
}

// The crossings of the visible structures whose boundary passes through an anatomy cell, from
// its corners' label bits, and the others' sides carried: p0 is where the stretch [t, t + len]
// starts in the cell, d the ray's direction, both in index space.
template <bool kCount>
inline void structure_events(const uint32_t labels[8], uint32_t visible, const glm::dvec3& p0,
                             const glm::dvec3& d, double t, double len, uint32_t* inside,
                             uint32_t* known, Event* events, int* n, Tally<kCount>& count) {
  uint32_t any = 0, all = ~0u;
  for (int c = 0; c < 8; ++c) {
    any |= labels[c];
    all &= labels[c];
  }
  // Cells wholly inside or outside a structure only move the side the ray is on.
  carry_known_structures(~(any & ~all) & visible, all, t, inside, known, events, n);
  for (uint32_t boundary = (any & ~all) & visible; boundary; boundary &= boundary - 1) {
    const int k = __builtin_ctz(boundary);
    float ind[8];
    for (int c = 0; c < 8; ++c) ind[c] = float((labels[c] >> k) & 1u);
    const RayCubic f = trilinear_along_ray(ind, p0, d);
    int8_t side = (*known >> k) & 1u ? (((*inside >> k) & 1u) ? 1 : -1) : 0;
    double roots[kMaxCubicCrossings];
    const int m = ray_cubic_crossings(f, 0.5, len, &side, roots, crossing_tolerance(1.0, 0.5));
    count(&RayCounters::cubics_solved);
    for (int q = 0; q < m; ++q)
      events[(*n)++] = {t + roots[q], EventKind::structure, uint8_t(k), f.derivative(roots[q]) > 0};
    *known |= 1u << k;
    *inside = side > 0 ? (*inside | (1u << k)) : (*inside & ~(1u << k));
  }
}

// Whether nothing in anatomy brick b can change the pixel: no isovalue inside its range
// (isosurfaces), transparent over its range (DVR), or below the maximum so far (MIP), and no
// visible structure boundary inside it.
inline bool anatomy_range_is_empty(const RenderScene& s, const AnatomyRange& r, double mip_max,
                                   uint32_t visible, bool at_eye) {
  const float lo = r.lo, hi = r.hi;
  if (s.mode == RenderMode::mip) return double(hi) <= mip_max;
  if (s.mode == RenderMode::isosurface) {
    for (const IsoSurface& iso : s.anatomy_surfaces)
      if (side_without_solving(lo, hi, iso.value, at_eye) == 0) return false;
  } else if (!s.transfer_function.transparent_over(lo, hi)) {
    return false;
  }
  if (s.labels && visible) {
    if (!s.label_bricks) return false;
    if ((r.any & ~r.all) & visible) return false;
  }
  return true;
}

inline AnatomyRange brick_range(const RenderScene& s, size_t b) {
  AnatomyRange r{s.anatomy->bricks().lo[b], s.anatomy->bricks().hi[b], 0u, 0u};
  if (s.label_bricks) {
    r.any = s.label_bricks->any[b];
    r.all = s.label_bricks->all[b];
  }
  return r;
}

// Anatomy shading at local position u of a cell: the trilinear blend of the shading-table
// entries of the eight corners' quantised normals, on the side facing the viewer.
inline ShadeTerms table_shading(const ShadingTable& table, const NormalVolume& normals,
                                const glm::ivec3& cell, const glm::dvec3& u, bool rising) {
  ShadeTerms st{0.f, 0.f};
  uint16_t codes[8];
  normals.cell_codes(cell, codes);
  for (int q = 0; q < 8; ++q) {
    const double w =
        ((q & 1) ? u.x : 1 - u.x) * ((q & 2) ? u.y : 1 - u.y) * ((q & 4) ? u.z : 1 - u.z);
    const auto& e = table[codes[q]];
    const ShadeTerms& side = rising ? e.opposite : e.along;
    st.diffuse += float(w) * side.diffuse;
    st.specular += float(w) * side.specular;
  }
  return st;
}

inline glm::vec3 lit(const glm::vec3& base, const ShadeTerms& s) {
  return base * s.diffuse + glm::vec3(s.specular);
}

// The DVR step [origin + k h, origin + (k + 1) h) holding t, so that the step's end lies past t
// even where rounding puts t a hair short of a boundary it has reached (else the rest of the
// segment would be taken as one piece with the previous step's sample).
inline double step_index(double t, double origin, double h) {
  double k = std::floor((t - origin) / h);
  if (!(origin + (k + 1.0) * h > t)) k += 1.0;
  return k;
}

// The anatomy's DVR steps along a ray: step k covers [t_in + k h, t_in + (k + 1) h], cut at
// t_out, and one sample at the middle of that span stands for the whole step, wherever cell or
// brick faces, surfaces or other grids split it. So every walk composes the same steps, and a
// walk that never visits cells (stepping through a brick sample by sample) needs no cell walk.
struct DvrSteps {
  double t_in, t_out, h;
  double begin(double k) const { return t_in + k * h; }
  double end(double k) const { return std::min(t_in + (k + 1.0) * h, t_out); }
  double mid(double k) const { return 0.5 * (begin(k) + end(k)); }
  // The first step after k whose middle is at t or after it, with k's middle before t: a few
  // steps on are counted, farther ones found by division.
  double first_after(double k, double t) const {
    for (int n = 0; n < 4; ++n)
      if (!(mid(k += 1.0) < t)) return k;
    return first_from(t);
  }
  // The first step whose middle is at t or after it.
  double first_from(double t) const {
    double k = std::max(0.0, std::floor((t - t_in) / h - 0.5));
    while (mid(k) < t) k += 1.0;
    while (k > 0.0 && mid(k - 1.0) >= t) k -= 1.0;
    return k;
  }
};

// A DVR step's medium, from the anatomy cell holding its sample: colour (lit in shaded DVR,
// with the normal facing against the ray's direction d in index space) and extinction per mm.
struct DvrSample {
  glm::vec3 color{0.0f};
  float extinction = 0.0f;
};
inline DvrSample dvr_sample(const RenderScene& s, const ShadingTable& table, const float c[8],
                            const glm::ivec3& cell, const glm::dvec3& u_raw, const glm::dvec3& d) {
  const glm::dvec3 u = glm::clamp(u_raw, 0.0, 1.0);
  DvrSample out;
  s.transfer_function.lookup(float(trilinear(c, u)), &out.color, &out.extinction);
  if (out.extinction > 0.0f && s.mode == RenderMode::dvr_shaded)
    out.color = lit(out.color, table_shading(table, *s.anatomy_normals, cell, u,
                                             glm::dot(trilinear_gradient(c, u), d) > 0.0));
  return out;
}

// A ray's maximum through the MIP window (nothing when the ray met no voxel).
inline void show_mip(const RenderScene& s, double mip_max, PixelResult* result) {
  if (!(mip_max > -INFINITY)) return;
  const float lo = s.mip_level - 0.5f * s.mip_window;
  const float g = std::clamp((float(mip_max) - lo) / s.mip_window, 0.0f, 1.0f);
  result->color = glm::vec3(g);
  result->alpha = g;  // below the window the volume is transparent, so the box edge vanishes
  result->mip_value = float(mip_max);
}

}  // namespace vista::cast_detail
