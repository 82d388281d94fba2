// Line rasterisation: coverage from the distance to the projected segment, depth from the
// closest approach of the 3D segment to each pixel's ray.
#include "render/lines.h"

#include <algorithm>
#include <cmath>

namespace vista {
namespace {

// Parameter u in [0,1] of the point on segment ab closest to the ray.
double closest_on_segment(const Ray& r, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 e = b - a, w = a - r.origin;
  const double ee = glm::dot(e, e), ed = glm::dot(e, r.direction);
  const double denom = ee - ed * ed;      // direction is unit
  if (!(denom > 1e-12 * ee)) return 0.0;  // segment parallel to the ray
  const double u = (ed * glm::dot(w, r.direction) - glm::dot(w, e)) / denom;
  return std::clamp(u, 0.0, 1.0);
}

// Inserts the line at depth t into the pixel's colour: what the ray composited in front of t
// stays in front, the rest is seen through the line.
void composite_line(const PixelResult& p, const VisibilityKnots& v, glm::vec4& out, double t,
                    const glm::vec3& line, float a) {
  glm::vec3 c_front(0.0f);
  float a_front = 0.0f;
  for (int k = 0; k < p.knot_count; ++k) {
    const VisibilityKnot knot = knot_of(p, v, k);
    if (!(knot.t <= t)) break;
    c_front = knot.color;
    a_front = knot.alpha;
  }
  const float vis = 1.0f - a_front;
  const glm::vec3 c = c_front + vis * a * line + (1.0f - a) * (glm::vec3(out) - c_front);
  out = glm::vec4(c, a_front + vis * a + (1.0f - a) * (out.a - a_front));
}

// A segment clipped to the part in front of the eye and projected: its pixel box and, row by
// row, the pixels within reach of it.
struct ProjectedSegment {
  glm::dvec3 a, b;   // clipped, in patient space
  glm::dvec2 pa, e;  // projected start, and end minus start
  double ee, len, half, reach;
  int x0, x1, y0, y1;

  bool project(const LineSegment& seg, const Camera& camera, const ColorImage& image) {
    a = seg.a;
    b = seg.b;
    if (camera.projection == Camera::Projection::perspective) {
      const double near = 1e-3;
      const double za = glm::dot(a - camera.eye, camera.forward);
      const double zb = glm::dot(b - camera.eye, camera.forward);
      if (za < near && zb < near) return false;
      if (za < near) a = a + (b - a) * ((near - za) / (zb - za));
      if (zb < near) b = b + (a - b) * ((near - zb) / (za - zb));
    }
    glm::dvec2 pb;
    if (!camera.project(a, &pa) || !camera.project(b, &pb)) return false;
    half = 0.5 * seg.width_px;
    x0 = std::max(0, int(std::floor(std::min(pa.x, pb.x) - half - 1)));
    x1 = std::min(image.width - 1, int(std::ceil(std::max(pa.x, pb.x) + half + 1)));
    y0 = std::max(0, int(std::floor(std::min(pa.y, pb.y) - half - 1)));
    y1 = std::min(image.height - 1, int(std::ceil(std::max(pa.y, pb.y) + half + 1)));
    e = pb - pa;
    ee = glm::dot(e, e);
    reach = half + 1.0;  // coverage is zero beyond half + 0.5 from the segment
    len = std::sqrt(ee);
    return true;
  }
  // Only the pixels of row y within reach of the infinite line through the segment: a long
  // diagonal would otherwise cost its whole bounding box.
  void span(int y, int* xa, int* xb) const {
    *xa = x0;
    *xb = x1;
    if (len > 0.0 && std::abs(e.y) > 1e-9 * len) {
      const double yc = y + 0.5;
      const double xc = pa.x + e.x * (yc - pa.y) / e.y;  // the line's x in this row
      const double w = reach * len / std::abs(e.y);
      *xa = std::max(x0, int(std::floor(xc - w)));
      *xb = std::min(x1, int(std::ceil(xc + w)));
    }
  }
};

void prepare(const ColorImage& image, LineDepth& line_depth) {
  const size_t pixels = size_t(image.width) * image.height;
  if (line_depth.depth.size() != pixels) line_depth.depth.assign(pixels, INFINITY);
}

// The rows y of draw_lines with y % step == phase, the scratch already of the image's size:
// interleaved, since a frame's lines gather in a few bands of rows.
void draw_line_rows(const std::vector<LineSegment>& lines, const Camera& camera,
                    const SampleLattice& visibility, int spacing, ColorImage& image,
                    LineDepth& line_depth, int phase, int step) {
  auto first_row = [&](int y0) { return y0 + ((phase - y0 % step) % step + step) % step; };
  ProjectedSegment ps;
  for (const LineSegment& seg : lines) {
    if (!ps.project(seg, camera, image)) continue;
    for (int y = first_row(ps.y0); y <= ps.y1; y += step) {
      int xa, xb;
      ps.span(y, &xa, &xb);
      for (int x = xa; x <= xb; ++x) {
        const glm::dvec2 c(x + 0.5, y + 0.5);
        const double u2 =
            ps.ee > 0.0 ? std::clamp(glm::dot(c - ps.pa, ps.e) / ps.ee, 0.0, 1.0) : 0.0;
        const double dist = glm::length(c - (ps.pa + ps.e * u2));
        const float cov = float(std::clamp(ps.half + 0.5 - dist, 0.0, 1.0));
        if (cov <= 0.0f) continue;
        const Ray r = camera.ray(c.x, c.y);
        const glm::dvec3 p3 = ps.a + (ps.b - ps.a) * closest_on_segment(r, ps.a, ps.b);
        const double t = glm::dot(p3 - r.origin, r.direction);
        float& ld = line_depth.depth[size_t(y) * image.width + x];
        if (t > ld) continue;  // a nearer line already covers this pixel
        const float alpha = cov * seg.opacity;
        const glm::ivec2 at = visibility.nearest(x, y, spacing);
        composite_line(visibility.at(at.x, at.y), visibility.knots(at.x, at.y), image.at(x, y), t,
                       seg.color, alpha);
        if (alpha >= 0.5f) ld = float(t);
      }
    }
  }
  // What was written lies in the spans just walked: walked again, they are reset.
  for (const LineSegment& seg : lines) {
    if (!ps.project(seg, camera, image)) continue;
    for (int y = first_row(ps.y0); y <= ps.y1; y += step) {
      int xa, xb;
      ps.span(y, &xa, &xb);
      if (xa <= xb)
        std::fill_n(line_depth.depth.begin() + ptrdiff_t(size_t(y) * image.width + xa), xb - xa + 1,
                    INFINITY);
    }
  }
}

}  // namespace

void draw_lines(const std::vector<LineSegment>& lines, const Camera& camera,
                const SampleLattice& visibility, int spacing, ColorImage& image,
                LineDepth& line_depth) {
  prepare(image, line_depth);
  draw_line_rows(lines, camera, visibility, spacing, image, line_depth, 0, 1);
}

void draw_lines(const std::vector<LineSegment>& lines, const Camera& camera,
                const SampleLattice& visibility, int spacing, ColorImage& image,
                LineDepth& line_depth, WorkerPool& pool) {
  prepare(image, line_depth);
  const int parts = pool.threads();
  auto job = [&](int worker) {
    draw_line_rows(lines, camera, visibility, spacing, image, line_depth, worker, parts);
  };
  pool.run(job);
}

void grid_box_outline(const GridGeometry& g, glm::vec3 color, float width_px,
                      std::span<LineSegment, 12> out) {
  const glm::dvec3 hi = glm::dvec3(g.dims - 1);
  size_t n = 0;
  // Each edge runs along one axis from a corner whose coordinate on that axis is 0.
  for (int axis = 0; axis < 3; ++axis)
    for (int c = 0; c < 4; ++c) {
      glm::dvec3 a(0.0);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      a[u] = (c & 1) ? hi[u] : 0.0;
      a[v] = (c & 2) ? hi[v] : 0.0;
      glm::dvec3 b = a;
      b[axis] = hi[axis];
      out[n++] = {g.patient_from_index(a), g.patient_from_index(b), color, width_px, 1.0f};
    }
}

void image_outline(const glm::dmat4& T_patient_pixel, glm::ivec2 size, glm::vec3 color,
                   float width_px, std::span<LineSegment, 4> out) {
  const double w = size.x - 1.0, h = size.y - 1.0;
  const glm::dvec2 corners[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  for (size_t k = 0; k < 4; ++k) {
    const glm::dvec2 a = corners[k], b = corners[(k + 1) % 4];
    out[k] = {glm::dvec3(T_patient_pixel * glm::dvec4(a, 0.0, 1.0)),
              glm::dvec3(T_patient_pixel * glm::dvec4(b, 0.0, 1.0)), color, width_px, 1.0f};
  }
}

}  // namespace vista
