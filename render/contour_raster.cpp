// Even-odd scan-line filling of planar contours, slab by slab along the grid's slice axis.
#include "render/contour_raster.h"

#include <algorithm>
#include <cmath>

namespace vista {
namespace {

struct ContourPlane {
  double k = 0.0;                   // slice coordinate in index space
  std::vector<size_t> index;        // contours on this plane
  double below = 0.5, above = 0.5;  // slab half-thicknesses in slices
};

}  // namespace

ContourRasterReport rasterise_contours(const std::vector<std::vector<glm::dvec3>>& contours,
                                       int bit, LabelVolume& labels) {
  using Problem = ContourRasterReport::Problem;
  ContourRasterReport report;
  report.contours.assign(contours.size(), Problem::none);
  const GridGeometry& g = labels.geometry;
  const glm::dmat4 T = g.T_index_patient();
  std::vector<std::vector<glm::dvec2>> flat(contours.size());
  std::vector<double> plane_k(contours.size(), 0.0);

  for (size_t c = 0; c < contours.size(); ++c) {
    const auto& pts = contours[c];
    bool finite = pts.size() >= 3;
    double k_lo = INFINITY, k_hi = -INFINITY, sum = 0.0;
    glm::dvec2 lo(INFINITY), hi(-INFINITY);
    int outside = 0;
    for (const glm::dvec3& p : pts) {
      const glm::dvec3 q = glm::dvec3(T * glm::dvec4(p, 1.0));
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) finite = false;
      k_lo = std::min(k_lo, q.z);
      k_hi = std::max(k_hi, q.z);
      sum += q.z;
      if (q.x < -0.5 || q.y < -0.5 || q.z < -0.5 || q.x > g.dims.x - 0.5 || q.y > g.dims.y - 0.5 ||
          q.z > g.dims.z - 0.5)
        ++outside;
      flat[c].emplace_back(q.x, q.y);
      lo = glm::min(lo, glm::dvec2(q));
      hi = glm::max(hi, glm::dvec2(q));
    }
    if (!finite) {
      report.contours[c] = Problem::degenerate;
      continue;
    }
    if (k_hi - k_lo > 0.25) {
      report.contours[c] = Problem::not_on_slices;
      continue;
    }
    plane_k[c] = sum / double(pts.size());
    // Wholly outside only when its bounds miss the grid: a contour may enclose the grid.
    if (hi.x < -0.5 || hi.y < -0.5 || lo.x > g.dims.x - 0.5 || lo.y > g.dims.y - 0.5 ||
        plane_k[c] < -0.5 || plane_k[c] > g.dims.z - 0.5)
      report.contours[c] = Problem::outside_grid;
    else if (outside > 0)
      report.contours[c] = Problem::partly_outside;  // kept: the inside part is filled
  }

  // Planes, in slice order.
  std::vector<size_t> order;
  for (size_t c = 0; c < contours.size(); ++c)
    if (report.contours[c] == Problem::none || report.contours[c] == Problem::partly_outside)
      order.push_back(c);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return plane_k[a] < plane_k[b]; });
  std::vector<ContourPlane> planes;
  for (size_t c : order) {
    if (planes.empty() || plane_k[c] - planes.back().k > 0.01) planes.push_back({plane_k[c], {}});
    planes.back().index.push_back(c);
  }
  for (size_t p = 0; p < planes.size(); ++p) {
    const double gap_below = p > 0 ? planes[p].k - planes[p - 1].k : -1.0;
    const double gap_above = p + 1 < planes.size() ? planes[p + 1].k - planes[p].k : -1.0;
    // An end plane's slab is as thick on its open side as on its other side.
    const double below = gap_below > 0 ? gap_below : gap_above;
    const double above = gap_above > 0 ? gap_above : gap_below;
    planes[p].below = below > 0 ? 0.5 * below : 0.5;
    planes[p].above = above > 0 ? 0.5 * above : 0.5;
  }

  std::vector<double> xs;
  const uint32_t mask = 1u << bit;
  size_t p = 0;
  for (int k = 0; k < g.dims.z && !planes.empty(); ++k) {
    while (p + 1 < planes.size() && std::abs(planes[p + 1].k - k) <= std::abs(planes[p].k - k)) ++p;
    const ContourPlane& plane = planes[p];
    // Half-open slab, so a slice midway between two planes belongs to exactly one.
    if (!(k >= plane.k - plane.below - 1e-9 && k < plane.k + plane.above - 1e-9)) continue;
    ++report.slices_filled;
    for (int j = 0; j < g.dims.y; ++j) {
      xs.clear();
      for (size_t c : plane.index) {
        const auto& q = flat[c];
        for (size_t e = 0; e < q.size(); ++e) {
          const glm::dvec2 a = q[e], b = q[(e + 1) % q.size()];
          // Half-open in y: a vertex on the scan line is counted once, a horizontal edge never.
          if ((a.y <= j && j < b.y) || (b.y <= j && j < a.y))
            xs.push_back(std::clamp(a.x + (j - a.y) * (b.x - a.x) / (b.y - a.y), -1.0,
                                    double(g.dims.x) + 1.0));
        }
      }
      std::sort(xs.begin(), xs.end());
      uint32_t* row =
          labels.bits.data() + size_t(g.dims.x) * (size_t(j) + size_t(g.dims.y) * size_t(k));
      for (size_t m = 0; m + 1 < xs.size(); m += 2) {
        const int i0 = std::max(0, int(std::ceil(xs[m])));
        const int i1 = std::min(g.dims.x - 1, int(std::ceil(xs[m + 1])) - 1);
        for (int i = i0; i <= i1; ++i) {
          if (!(row[i] & mask)) ++report.voxels;
          row[i] |= mask;
        }
      }
    }
  }
  return report;
}

namespace {

bool point_in_polygon(const glm::dvec2& p, const std::vector<glm::dvec2>& q) {
  bool inside = false;
  for (size_t e = 0, f = q.size() - 1; e < q.size(); f = e++)
    if ((q[e].y > p.y) != (q[f].y > p.y) &&
        p.x < q[f].x + (p.y - q[f].y) * (q[e].x - q[f].x) / (q[e].y - q[f].y))
      inside = !inside;
  return inside;
}

double polygon_area(const std::vector<glm::dvec2>& q) {
  double a = 0.0;
  for (size_t e = 0, f = q.size() - 1; e < q.size(); f = e++)
    a += q[f].x * q[e].y - q[e].x * q[f].y;
  return std::abs(0.5 * a);
}

}  // namespace

double contour_volume_mm3(const std::vector<std::vector<glm::dvec3>>& contours,
                          const glm::dvec3& normal, double lone_thickness_mm) {
  const glm::dvec3 n = glm::normalize(normal);
  // An in-plane basis.
  const glm::dvec3 u = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0))
                                                          : glm::cross(n, glm::dvec3(0, 1, 0)));
  const glm::dvec3 v = glm::cross(n, u);
  struct Flat {
    double h;
    std::vector<glm::dvec2> pts;
  };
  std::vector<Flat> flat;
  for (const auto& c : contours) {
    if (c.size() < 3) continue;
    Flat f{0.0, {}};
    bool finite = true;
    for (const glm::dvec3& p : c) {
      f.h += glm::dot(p, n);
      f.pts.emplace_back(glm::dot(p, u), glm::dot(p, v));
      finite = finite && std::isfinite(f.pts.back().x) && std::isfinite(f.pts.back().y);
    }
    if (!finite) continue;
    f.h /= double(c.size());
    flat.push_back(std::move(f));
  }
  std::sort(flat.begin(), flat.end(), [](const Flat& a, const Flat& b) { return a.h < b.h; });
  // Planes: contours within 0.01 mm of each other's height.
  std::vector<std::pair<double, double>> plane_area;  // height, even-odd area
  for (size_t a = 0; a < flat.size();) {
    size_t b = a;
    while (b < flat.size() && flat[b].h - flat[a].h < 0.01) ++b;
    double area = 0.0;
    for (size_t i = a; i < b; ++i) {
      int depth = 0;
      for (size_t j = a; j < b; ++j)
        if (j != i && point_in_polygon(flat[i].pts[0], flat[j].pts)) ++depth;
      area += (depth % 2 ? -1.0 : 1.0) * polygon_area(flat[i].pts);
    }
    plane_area.emplace_back(flat[a].h, area);
    a = b;
  }
  double volume = 0.0;
  for (size_t p = 0; p < plane_area.size(); ++p) {
    const double below = p > 0 ? plane_area[p].first - plane_area[p - 1].first : -1.0;
    const double above =
        p + 1 < plane_area.size() ? plane_area[p + 1].first - plane_area[p].first : -1.0;
    const double thickness = below < 0 && above < 0 ? lone_thickness_mm
                             : below < 0            ? above
                             : above < 0            ? below
                                                    : 0.5 * (below + above);
    volume += plane_area[p].second * thickness;
  }
  return volume;
}

}  // namespace vista
