// Everything one frame renders, as plain data the ray caster reads (it owns nothing).
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "render/brick_grid.h"
#include "render/normals.h"
#include "render/polygon.h"
#include "render/shading.h"
#include "render/transfer_function.h"
#include "render/volume.h"

namespace vista {

enum class RenderMode { isosurface, dvr, dvr_shaded, mip };

class CellMasks;
class TransferMasks;
class MipColumns;

struct IsoSurface {
  float value = 0;
  glm::vec3 color{1.0f};
  float opacity = 1.0f;
};

struct StructureStyle {
  std::string name;
  glm::vec3 color{1.0f};
  float opacity = 0.5f;
  bool visible = true;
};

inline constexpr int kMaxAnatomySurfaces = 8;
inline constexpr int kMaxDoseSurfaces = 3;
inline constexpr int kMaxUltrasoundSurfaces = 2;
inline constexpr int kMaxContourLevels = 7;
inline constexpr int kMaxPolygons = 16;

struct CutPlaneStyle {
  float window = 400.0f, level = 40.0f;  // anatomy grey scale, in anatomy units
  std::vector<float> contour_levels;     // dose levels, at most kMaxContourLevels
  std::vector<glm::vec3> contour_colors;
  float contour_width_px = 1.5f;
  bool cut_away_viewer_side = false;
  int polygon_index = -1;  // which polygon in RenderScene::polygons is the cut plane
  // Reconstructed ultrasound on the plane, in its own grey window over the anatomy.
  bool show_ultrasound = true;
  float ultrasound_window = 255.0f, ultrasound_level = 127.5f, ultrasound_opacity = 0.85f;
};

struct RenderScene {
  RenderMode mode = RenderMode::isosurface;
  // Anatomy: scalar volume, its precomputed normals, and the label volume on the same grid.
  const RenderVolume* anatomy = nullptr;
  const NormalVolume* anatomy_normals = nullptr;
  // Per-cell isosurface masks for the anatomy's surfaces; used while they match them (an
  // isovalue edit without a rebuild only costs speed).
  const CellMasks* anatomy_masks = nullptr;
  std::vector<IsoSurface> anatomy_surfaces;
  TransferFunction transfer_function;  // DVR modes
  // Per-cell masks of where the transfer function may show the anatomy; used while they match.
  const TransferMasks* anatomy_transfer_masks = nullptr;
  // Per-brick column maxima of a 16-bit anatomy for MIP; used while they match it.
  const MipColumns* anatomy_mip_columns = nullptr;
  float dvr_step_mm = 1.0f;  // at least 1/kMinStepsPerVoxel of the smallest voxel spacing
  float mip_window = 2000.0f, mip_level = 1000.0f;
  const LabelVolume* labels = nullptr;
  const LabelBricks* label_bricks = nullptr;  // without it, bricks with visible labels are walked
  std::vector<StructureStyle> structures;     // index = bit in the label volume
  // Dose: dynamic, gradients computed on the fly.
  const RenderVolume* dose = nullptr;
  std::vector<IsoSurface> dose_surfaces;
  // Freehand ultrasound, reconstructed while the session runs: dynamic like the dose.
  const RenderVolume* ultrasound = nullptr;
  std::vector<IsoSurface> ultrasound_surfaces;
  // Its own DVR (emission and absorption, whatever the mode), when not empty.
  TransferFunction ultrasound_transfer;
  float ultrasound_step_mm = 0.5f;

  std::vector<Polygon> polygons;
  CutPlaneStyle cut_plane;

  Lighting lighting;
  glm::vec3 background{0.0f};
  float opacity_cutoff = 0.98f;      // early ray termination
  bool empty_space_skipping = true;  // jump over bricks that cannot contribute
};

// The finest DVR step accepted, as a fraction of the grid's smallest voxel spacing.
inline constexpr int kMinStepsPerVoxel = 100;

// Throws InputError when the scene breaks a limit or two volumes that must share a grid do
// not.
void validate_render_scene(const RenderScene& scene);

}  // namespace vista
