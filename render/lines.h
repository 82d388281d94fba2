// Antialiased 3D line segments composited into a ray-cast frame, depth-tested against the
// volume's visibility and against each other.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "core/grid_geometry.h"
#include "core/image.h"
#include "core/rt/worker_pool.h"
#include "render/camera.h"
#include "render/sample_lattice.h"

namespace vista {

struct LineSegment {
  glm::dvec3 a{0.0}, b{0.0};
  glm::vec3 color{1.0f};
  float width_px = 1.5f;
  float opacity = 1.0f;
};

// Line drawing's scratch, reused from frame to frame: the depth of the nearest opaque line at
// each pixel, infinite between calls. A call resets only the pixels its lines reach (a frame's
// lines reach a few thousand; clearing all of them cost a tenth of a millisecond a frame).
struct LineDepth {
  std::vector<float> depth;
};

// The 12 edges of a grid's voxel-centre box in patient space (a volume's bounds).
void grid_box_outline(const GridGeometry& g, glm::vec3 color, float width_px,
                      std::span<LineSegment, 12> out);
// The 4 edges of a w x h image whose pixel (x, y) lies at T_patient_pixel (x, y, 0), through
// its corner pixels' centres (a tracked ultrasound frame).
void image_outline(const glm::dmat4& T_patient_pixel, glm::ivec2 size, glm::vec3 color,
                   float width_px, std::span<LineSegment, 4> out);

// Draws every segment into the full-resolution image, after resampling. A line fragment at
// depth t is seen through whatever the nearest ray sample (lattice at `spacing`) had
// composited in front of t, and a nearer line hides a farther one. Allocates only when the
// image's size changes.
void draw_lines(const std::vector<LineSegment>& lines, const Camera& camera,
                const SampleLattice& visibility, int spacing, ColorImage& image,
                LineDepth& line_depth);
// The same with the image's rows shared among the pool's workers: each pixel's lines are drawn
// in the same order by whichever worker holds its row, so the image is the same for any split.
void draw_lines(const std::vector<LineSegment>& lines, const Camera& camera,
                const SampleLattice& visibility, int spacing, ColorImage& image,
                LineDepth& line_depth, WorkerPool& pool);

}  // namespace vista
