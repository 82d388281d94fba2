// Limits and consistency checks of a RenderScene, made once per frame before any ray.
#include "render/render_scene.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "core/error.h"

namespace vista {

void validate_render_scene(const RenderScene& s) {
  if (s.anatomy_surfaces.size() > size_t(kMaxAnatomySurfaces))
    throw InputError("scene", "at most " + std::to_string(kMaxAnatomySurfaces) +
                                  " anatomy isosurfaces are supported");
  if (s.dose_surfaces.size() > size_t(kMaxDoseSurfaces))
    throw InputError("scene", "at most 3 dose isosurfaces are supported");
  if (s.ultrasound_surfaces.size() > size_t(kMaxUltrasoundSurfaces))
    throw InputError("scene", "at most 2 ultrasound isosurfaces are supported");
  if (s.structures.size() > size_t(kMaxStructures))
    throw InputError("scene", "at most 32 structures are supported");
  if (s.polygons.size() > size_t(kMaxPolygons))
    throw InputError("scene", "at most 16 polygons are supported");
  if (s.cut_plane.contour_levels.size() > size_t(kMaxContourLevels))
    throw InputError("scene", "at most 7 isocontour levels are supported");
  if (s.cut_plane.contour_colors.size() < s.cut_plane.contour_levels.size())
    throw InputError("scene", "every isocontour level needs a colour");
  if (s.anatomy && !s.anatomy_normals)
    throw InputError("scene", "anatomy needs its precomputed normals");
  if (s.labels && (!s.anatomy || s.labels->geometry.dims != s.anatomy->geometry().dims))
    throw InputError("scene", "the label volume must share the anatomy grid");
  if ((s.mode == RenderMode::dvr || s.mode == RenderMode::dvr_shaded) &&
      s.transfer_function.empty())
    throw InputError("scene", "direct volume rendering needs a transfer function");
  if (!(s.dvr_step_mm > 0.0f)) throw InputError("scene", "DVR step must be > 0");
  // A step far below the voxels adds no detail (the interpolant is trilinear within a cell)
  // and costs without bound: 1e-7 mm would take hours for a small image.
  auto check_step = [](const RenderVolume* grid, float step, const char* what) {
    if (!grid) return;
    const glm::dvec3 sp = grid->geometry().spacing;
    const double finest = std::min({sp.x, sp.y, sp.z}) / kMinStepsPerVoxel;
    if (double(step) < finest * (1.0 - 1e-6)) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "%s step %g mm is below %g mm, 1/%d of the smallest voxel spacing", what,
                    double(step), finest, kMinStepsPerVoxel);
      throw InputError("scene", text);
    }
  };
  if (s.mode == RenderMode::dvr || s.mode == RenderMode::dvr_shaded)
    check_step(s.anatomy, s.dvr_step_mm, "DVR");
  if (!s.ultrasound_transfer.empty()) {
    if (!(s.ultrasound_step_mm > 0.0f)) throw InputError("scene", "ultrasound step must be > 0");
    check_step(s.ultrasound, s.ultrasound_step_mm, "ultrasound DVR");
  }
}

}  // namespace vista
