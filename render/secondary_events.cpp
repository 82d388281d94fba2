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
                                 double t_min, double t_max, double dose_entry)
    : s_(s), camera_(camera), ray_(ray) {
  polygons_.find(s, ray);
  if (!s.dose || s.dose_surfaces.empty() || dose_entry == INFINITY) return;
  const glm::dmat4& T = s.dose->T_index_patient();
  dose_left_ =
      dose_.start(glm::dvec3(T * glm::dvec4(ray.origin, 1.0)), glm::dmat3(T) * ray.direction,
                  s.dose->geometry().dims, std::max(t_min, dose_entry), t_max);
  dose_to_patient_ = glm::transpose(glm::dmat3(T));
  eye_in_dose_ = dose_.t_in <= 0.0;
}

template <bool kCount>
void SecondaryEvents::dose_step(Tally<kCount>& count) {
  if (!dose_.entered) {
    dose_.advance();
    t_ = dose_.t_in;
    return;
  }
  const BrickGrid& bricks = s_.dose->bricks();
  const std::vector<IsoSurface>& surfaces = s_.dose_surfaces;
  if (s_.empty_space_skipping && !dose_.skipping) {
    const size_t b = bricks.index(dose_.cell);
    if (b != dose_brick_) {
      bool empty = true;
      for (const IsoSurface& iso : surfaces)
        empty = empty && side_without_solving(bricks.lo[b], bricks.hi[b], iso.value,
                                              eye_in_dose_ && t_ == dose_.t_in) != 0;
      count(&RayCounters::bricks_tested);
      if (empty) {
        dose_.skip_brick();
        count(&RayCounters::bricks_skipped);
      } else {
        dose_brick_ = b;
      }
    }
  }
  const double t = t_, t_end = std::max(t, dose_.next_boundary()), len = t_end - t;
  Event events[kMaxCubicCrossings * kMaxDoseSurfaces];
  int n = 0;
  if (len > 0.0) {
    count(&RayCounters::segments);
    if (dose_.skipping) {
      const size_t b = bricks.index(dose_.cell);
      for (size_t i = 0; i < surfaces.size(); ++i)
        carry_known_side(&side_[i],
                         side_without_solving(bricks.lo[b], bricks.hi[b], surfaces[i].value), t,
                         EventKind::dose, i, events, &n);
    } else {
      s_.dose->cell_corners(dose_.cell.x, dose_.cell.y, dose_.cell.z, corners_);
      count(&RayCounters::cells_loaded);
      float lo, hi;
      corner_range_scalar(corners_, &lo, &hi);
      RayCubic f;
      bool have = false;
      surface_events(
          surfaces, lo, hi, eye_in_dose_, t, len, EventKind::dose, side_,
          [&]() -> const RayCubic& {
            if (!have) f = trilinear_along_ray(corners_, dose_.local(t), dose_.d);
            have = true;
            return f;
          },
          events, &n, count);
    }
  }
  // Shaded now, while the walker stands in the events' cell.
  sort_events(events, n);
  head_ = 0;
  n_pending_ = n;
  for (int e = 0; e < n; ++e) {
    const IsoSurface& surf = surfaces[events[e].index];
    const glm::dvec3 u = glm::clamp(dose_.local(events[e].t), 0.0, 1.0);
    pending_[e] = {events[e].t,
                   lit(surf.color, shade_gradient(s_.lighting, dose_to_patient_,
                                                  trilinear_gradient(corners_, u), events[e].rising,
                                                  ray_.direction)),
                   surf.opacity, events[e].index};
  }
  dose_.advance();
  t_ = t_end;
  dose_left_ = !dose_.done;
}

template <bool kCount>
bool SecondaryEvents::composite_before(double before, Accumulator& acc, PixelResult* result,
                                       Tally<kCount>& count) {
  const float cutoff = s_.opacity_cutoff;
  while (acc.alpha < cutoff) {
    // The pending crossings are the dose walk's nearest: any later stretch lies beyond them.
    if (head_ == n_pending_ && dose_left_ && t_ < before) {
      dose_step(count);
      continue;
    }
    const double td = head_ < n_pending_ ? pending_[head_].t : INFINITY;
    const double tp = next_polygon_ < polygons_.n ? polygons_.t[next_polygon_] : INFINITY;
    if (td <= tp) {  // a dose crossing before a polygon at the same depth, as it is found first
      if (!(td < before)) break;
      const Pending& e = pending_[head_++];
      composite_event(acc, result, count, e.t, EventKind::dose, e.index, e.color, e.alpha);
    } else {
      if (!(tp < before)) break;
      const uint8_t p = polygons_.index[next_polygon_++];
      glm::vec3 color;
      float alpha;
      shade_polygon(s_, camera_, s_.polygons[p], ray_, tp, &color, &alpha);
      composite_event(acc, result, count, tp, EventKind::polygon, p, color, alpha);
    }
  }
  return acc.alpha < cutoff;
}

template bool SecondaryEvents::composite_before(double, Accumulator&, PixelResult*, Tally<false>&);
template bool SecondaryEvents::composite_before(double, Accumulator&, PixelResult*, Tally<true>&);

}  // namespace vista::cast_detail
