// Analytic head phantom: ellipsoids and cylinders sampled with 2x2x2 supersampling.
#include "sim/phantom/head_phantom.h"

#include <cmath>

namespace vista {
namespace {

double ellipsoid(const glm::dvec3& p, const glm::dvec3& c, const glm::dvec3& r) {
  const glm::dvec3 q = (p - c) / r;
  return glm::dot(q, q);  // < 1 inside
}

struct Tissue {
  double hu;
  uint32_t label_bits;
};

enum Label : uint32_t { kBody = 0, kBrain, kTumour, kEyeL, kEyeR, kCord, kLabelCount };

const glm::dvec3 kTumourCentre(-52.0, 5.0, 5.0);  // patient right (-x), near the ear

// Innermost tissue wins, as in the body: later tests override earlier ones.
Tissue tissue_at(const glm::dvec3& p) {
  Tissue t{-1000.0, 0};
  if (ellipsoid(p, {0, 0, 0}, {78, 98, 112}) >= 1.0) return t;
  t = {40.0, 1u << kBody};
  const double skull_outer = ellipsoid(p, {0, 0, 8}, {72, 92, 102});
  const double skull_inner = ellipsoid(p, {0, 0, 8}, {65, 85, 95});
  if (p.z > -45.0 && skull_outer < 1.0) {
    t.hu = skull_inner < 1.0 ? 30.0 : 1200.0;
    if (skull_inner < 1.0) t.label_bits |= 1u << kBrain;
  }
  for (int side = 0; side < 2; ++side) {
    const glm::dvec3 c(side == 0 ? 33.0 : -33.0, -74.0, -8.0);
    if (ellipsoid(p, c, glm::dvec3(12.0)) < 1.0) {
      t.hu = 10.0;
      t.label_bits = (t.label_bits & ~(1u << kBrain)) | (1u << (side == 0 ? kEyeL : kEyeR));
    }
  }
  // Cervical spine: a bony ring around the cord below the skull base.
  const double rr = std::hypot(p.x, p.y - 38.0);
  if (p.z < -30.0) {
    if (rr < 16.0) t.hu = 700.0;
    if (rr < 6.5) {
      t.hu = 35.0;
      t.label_bits |= 1u << kCord;
    }
  }
  if (ellipsoid(p, kTumourCentre, glm::dvec3(16.0, 14.0, 15.0)) < 1.0) {
    t.hu = 70.0;
    t.label_bits |= 1u << kTumour;
  }
  return t;
}

}  // namespace

Phantom make_head_phantom(double spacing) {
  Phantom ph;
  const glm::dvec3 extent(180.0, 220.0, 240.0);
  GridGeometry g;
  g.dims = glm::ivec3(glm::ceil(extent / spacing)) + 1;
  g.spacing = glm::dvec3(spacing);
  g.origin = -0.5 * glm::dvec3(g.dims - 1) * spacing;
  ph.ct.geometry = g;
  ph.labels.geometry = g;
  std::vector<uint16_t> ct(size_t(g.voxel_count()));
  ph.labels.bits.resize(ct.size());
  size_t n = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i, ++n) {
        const glm::dvec3 p = g.patient_from_index({i, j, k});
        double hu = 0.0;
        for (int s = 0; s < 8; ++s) {
          const glm::dvec3 o((s & 1) ? 0.25 : -0.25, (s & 2) ? 0.25 : -0.25,
                             (s & 4) ? 0.25 : -0.25);
          hu += tissue_at(p + o * spacing).hu;
        }
        ct[n] = uint16_t(std::lround(hu / 8.0 + 1024.0));
        ph.labels.bits[n] = tissue_at(p).label_bits;
      }
  ph.ct.voxels = std::move(ct);
  ph.structures.resize(kLabelCount);
  ph.structures[kBody] = {"Body", {0.9f, 0.75f, 0.65f}, 0.0f, false};
  ph.structures[kBrain] = {"Brain", {0.85f, 0.7f, 0.8f}, 0.0f, false};
  ph.structures[kTumour] = {"Tumour", {1.0f, 0.2f, 0.2f}, 0.8f, true};
  ph.structures[kEyeL] = {"Eye L", {0.2f, 0.6f, 1.0f}, 0.7f, true};
  ph.structures[kEyeR] = {"Eye R", {0.2f, 0.6f, 1.0f}, 0.7f, true};
  ph.structures[kCord] = {"Spinal cord", {1.0f, 0.9f, 0.2f}, 0.8f, true};
  ph.tumour_centre = kTumourCentre;
  return ph;
}

}  // namespace vista
