// What every variant of the ray caster shares: surface events, front-to-back compositing with
// visibility knots, carried sides, brick emptiness and table shading at an anatomy crossing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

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
  explicit Accumulator(PixelResult* result) : out(result) {}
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
      out->knots[k] = {float(t), alpha, color};
      last_knot_alpha = alpha;
    }
  }
};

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
