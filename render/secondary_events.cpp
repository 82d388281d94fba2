// Dose isosurface crossings on the dose grid's own walk, and polygon hits, merged by depth into an
// isosurface ray's anatomy walk.
#include "render/secondary_events.h"

#include <algorithm>
#include <cmath>

#include "render/simd_minmax.h"

namespace vista::cast_detail {

void shade_polygon(const RenderScene& s, const Camera& camera, const Polygon& poly, const Ray& ray,
                   double t, glm::vec3* color_out, float* alpha_out) {
  const glm::dvec3 dir = ray.direction;
  const glm::dvec3 p = ray.origin + dir * t;
  float alpha = poly.opacity;
  glm::vec3 color;
  if (!poly.is_cut_plane) {
    const glm::dvec3 facing =
        glm::dot(poly.plane.normal, dir) < 0.0 ? poly.plane.normal : -poly.plane.normal;
    *color_out = lit(poly.color, shade(s.lighting, facing, dir));
    *alpha_out = alpha;
    return;
  }
  color = poly.color;
  float v;
  if (s.anatomy && s.anatomy->sample(p, &v)) {
    const float lo = s.cut_plane.level - 0.5f * s.cut_plane.window;
    const float grey = std::clamp((v - lo) / s.cut_plane.window, 0.0f, 1.0f);
    color = glm::vec3(grey);
    // Below the window (air) the plane fades out, so it does not hide the scene behind it
    // with a black sheet.
    alpha *= std::min(1.0f, grey * 8.0f);
  }
  if (s.ultrasound && s.cut_plane.show_ultrasound && s.ultrasound->sample(p, &v) && v > 0.0f) {
    // The reconstructed echoes over the anatomy, in their own grey window.
    const float lo = s.cut_plane.ultrasound_level - 0.5f * s.cut_plane.ultrasound_window;
    const float grey = std::clamp((v - lo) / s.cut_plane.ultrasound_window, 0.0f, 1.0f);
    color = glm::mix(color, glm::vec3(grey), s.cut_plane.ultrasound_opacity);
    alpha = std::max(alpha, s.cut_plane.ultrasound_opacity);
  }
  glm::dvec3 g;
  if (s.dose && !s.cut_plane.contour_levels.empty() && s.dose->sample_with_gradient(p, &v, &g)) {
    // Distance to each isocontour from the in-plane gradient: exact for linear dose, and
    // independent of how the plane is oriented.
    const glm::dvec3 gp = g - poly.plane.normal * glm::dot(g, poly.plane.normal);
    const double gl = glm::length(gp);
    const double foot = camera.pixel_footprint(t);
    const double half = 0.5 * s.cut_plane.contour_width_px * foot;
    for (size_t L = 0; L < s.cut_plane.contour_levels.size(); ++L) {
      const double diff = std::abs(double(v) - s.cut_plane.contour_levels[L]);
      const double dist = gl > 0.0 ? diff / gl : (diff == 0.0 ? 0.0 : INFINITY);
      const float cov = float(std::clamp((half - dist) / foot + 0.5, 0.0, 1.0));
      color += (s.cut_plane.contour_colors[L] - color) * cov;
      alpha = std::max(alpha, cov);  // isocontours stay opaque on a translucent plane
    }
  }
  *color_out = color;
  *alpha_out = alpha;
}

void PolygonHits::find(const RenderScene& s, const Ray& ray) {
  n = 0;
  for (size_t p = 0; p < s.polygons.size(); ++p) {
    const double hit = s.polygons[p].intersect(ray);
    if (hit < 0.0) continue;
    int j = n++;
    while (j > 0 && t[j - 1] > hit) {
      t[j] = t[j - 1];
      index[j] = index[j - 1];
      --j;
    }
    t[j] = hit;
    index[j] = uint8_t(p);
  }
}

SecondaryEvents::SecondaryEvents(const RenderScene& s, const Camera& camera, const Ray& ray,
                                 double t_min, double t_max, double dose_entry, uint32_t structures,
                                 double structure_entry)
    : s_(s),
      camera_(camera),
      ray_(ray),
      visible_(s.labels && s.anatomy && structure_entry != INFINITY ? structures : 0u) {
  polygons_.find(s, ray);
  if (visible_) structures_.start(*s.anatomy, ray, std::max(t_min, structure_entry), t_max);
  if (!s.dose || s.dose_surfaces.empty() || dose_entry == INFINITY) return;
  dose_.start(*s.dose, ray, std::max(t_min, dose_entry), t_max);
  eye_in_dose_ = dose_.walker.t_in <= 0.0;
}

template <bool kCount>
void SecondaryEvents::dose_step(Tally<kCount>& count) {
  GridWalker& w = dose_.walker;
  if (!w.entered) {
    w.advance();
    dose_.t = w.t_in;
    return;
  }
  const BrickGrid& bricks = s_.dose->bricks();
  const std::vector<IsoSurface>& surfaces = s_.dose_surfaces;
  if (s_.empty_space_skipping && !w.skipping) {
    const size_t b = bricks.index(w.cell);
    if (b != dose_.brick) {
      bool empty = true;
      for (const IsoSurface& iso : surfaces)
        empty = empty && side_without_solving(bricks.lo[b], bricks.hi[b], iso.value,
                                              eye_in_dose_ && dose_.t == w.t_in) != 0;
      count(&RayCounters::bricks_tested);
      if (empty) {
        w.skip_brick();
        count(&RayCounters::bricks_skipped);
      } else {
        dose_.brick = b;
      }
    }
  }
  const double t = dose_.t, t_end = std::max(t, w.next_boundary()), len = t_end - t;
  Event events[kMaxCubicCrossings * kMaxDoseSurfaces];
  int n = 0;
  if (len > 0.0) {
    count(&RayCounters::segments);
    if (w.skipping) {
      const size_t b = bricks.index(w.cell);
      for (size_t i = 0; i < surfaces.size(); ++i)
        carry_known_side(&dose_side_[i],
                         side_without_solving(bricks.lo[b], bricks.hi[b], surfaces[i].value), t,
                         EventKind::dose, i, events, &n);
    } else {
      s_.dose->cell_corners(w.cell.x, w.cell.y, w.cell.z, corners_);
      count(&RayCounters::cells_loaded);
      float lo, hi;
      corner_range_scalar(corners_, &lo, &hi);
      RayCubic f;
      bool have = false;
      surface_events(
          surfaces, lo, hi, eye_in_dose_, t, len, EventKind::dose, dose_side_,
          [&]() -> const RayCubic& {
            if (!have) f = trilinear_along_ray(corners_, w.local(t), w.d);
            have = true;
            return f;
          },
          events, &n, count);
    }
  }
  // Shaded now, while the walker stands in the events' cell.
  sort_events(events, n);
  dose_.head = 0;
  dose_.n = n;
  for (int e = 0; e < n; ++e) {
    const IsoSurface& surf = surfaces[events[e].index];
    const glm::dvec3 u = glm::clamp(w.local(events[e].t), 0.0, 1.0);
    dose_.pending[e] = {events[e].t,
                        lit(surf.color, shade_gradient(s_.lighting, dose_.to_patient,
                                                       trilinear_gradient(corners_, u),
                                                       events[e].rising, ray_.direction)),
                        surf.opacity, events[e].index};
  }
  w.advance();
  dose_.t = t_end;
  dose_.left = !w.done;
}

template <bool kCount>
void SecondaryEvents::structure_step(Tally<kCount>& count) {
  GridWalker& w = structures_.walker;
  if (!w.entered) {
    w.advance();
    structures_.t = w.t_in;
    return;
  }
  const LabelBricks* bricks = s_.label_bricks;
  const BrickGrid& grid_bricks = s_.anatomy->bricks();
  // Bricks without a visible structure's boundary are inside or outside each as a whole.
  auto boundary_in = [&](size_t b) { return ((bricks->any[b] & ~bricks->all[b]) & visible_) != 0; };
  if (bricks && !w.skipping) {
    const size_t b = grid_bricks.index(w.cell);
    if (b != structures_.brick) {
      count(&RayCounters::bricks_tested);
      if (!boundary_in(b)) {
        w.skip_brick();
        count(&RayCounters::bricks_skipped);
      } else {
        structures_.brick = b;
      }
    }
  }
  const double t = structures_.t, t_end = std::max(t, w.next_boundary()), len = t_end - t;
  Event events[kMaxCubicCrossings * kMaxStructures];
  uint32_t labels[8] = {};
  int n = 0;
  if (len > 0.0) {
    count(&RayCounters::segments);
    if (w.skipping)
      carry_known_structures(visible_, bricks->all[grid_bricks.index(w.cell)], t, &struct_inside_,
                             &struct_known_, events, &n);
    else {
      label_corners(*s_.labels, *s_.anatomy, w.cell, labels);
      structure_events(labels, visible_, w.local(t), w.d, t, len, &struct_inside_, &struct_known_,
                       events, &n, count);
    }
  }
  sort_events(events, n);
  structures_.head = 0;
  structures_.n = n;
  for (int e = 0; e < n; ++e) {
    const StructureStyle& st = s_.structures[events[e].index];
    float ind[8];
    for (int c = 0; c < 8; ++c) ind[c] = float((labels[c] >> events[e].index) & 1u);
    const glm::dvec3 u = glm::clamp(w.local(events[e].t), 0.0, 1.0);
    structures_.pending[e] = {
        events[e].t,
        lit(st.color, shade_gradient(s_.lighting, structures_.to_patient,
                                     trilinear_gradient(ind, u), events[e].rising, ray_.direction)),
        st.opacity, events[e].index};
  }
  w.advance();
  structures_.t = t_end;
  structures_.left = !w.done;
}

template <bool kCount>
bool SecondaryEvents::composite_before(double before, Accumulator& acc, PixelResult* result,
                                       Tally<kCount>& count, bool through) {
  auto ahead = [&](double t) { return t < before || (through && t == before); };
  const float cutoff = s_.opacity_cutoff;
  while (acc.alpha < cutoff) {
    // Each walk's pending crossings are its nearest: any later stretch lies beyond them.
    step_until_known(before, through, count);
    const double ts = structures_.front_t(), td = dose_.front_t();
    const double tp = next_polygon_ < polygons_.n ? polygons_.t[next_polygon_] : INFINITY;
    // At one depth: structures, dose, polygons, the order the general walk finds them in.
    if (ts <= td && ts <= tp) {
      if (!ahead(ts)) break;
      const auto& e = structures_.pending[structures_.head++];
      composite_event(acc, result, count, e.t, EventKind::structure, e.index, e.color, e.alpha);
    } else if (td <= tp) {
      if (!ahead(td)) break;
      const auto& e = dose_.pending[dose_.head++];
      composite_event(acc, result, count, e.t, EventKind::dose, e.index, e.color, e.alpha);
    } else {
      if (!ahead(tp)) break;
      const uint8_t p = polygons_.index[next_polygon_++];
      glm::vec3 color;
      float alpha;
      shade_polygon(s_, camera_, s_.polygons[p], ray_, tp, &color, &alpha);
      composite_event(acc, result, count, tp, EventKind::polygon, p, color, alpha);
    }
  }
  return acc.alpha < cutoff;
}

template <bool kCount>
double SecondaryEvents::next_event(double limit, Tally<kCount>& count) {
  step_until_known(limit, false, count);
  const double tp = next_polygon_ < polygons_.n ? polygons_.t[next_polygon_] : INFINITY;
  return std::min({structures_.front_t(), dose_.front_t(), tp});
}

template bool SecondaryEvents::composite_before(double, Accumulator&, PixelResult*, Tally<false>&,
                                                bool);
template bool SecondaryEvents::composite_before(double, Accumulator&, PixelResult*, Tally<true>&,
                                                bool);
template double SecondaryEvents::next_event(double, Tally<false>&);
template double SecondaryEvents::next_event(double, Tally<true>&);

}  // namespace vista::cast_detail
