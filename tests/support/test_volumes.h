// Analytic volumes and minimal scenes with known answers, shared by the render tests.
#pragma once

#include <cmath>
#include <functional>
#include <memory>

#include "render/cell_masks.h"
#include "render/normals.h"
#include "render/render_scene.h"
#include "render/volume.h"

namespace vista::test {

// A grid whose voxel (i,j,k) holds f(patient position).
inline RenderVolume sampled_volume(const GridGeometry& g,
                                   const std::function<double(const glm::dvec3&)>& f) {
  std::vector<float> v(size_t(g.voxel_count()));
  size_t n = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) v[n++] = float(f(g.patient_from_index({i, j, k})));
  return RenderVolume(g, std::move(v));
}

inline GridGeometry cube_grid(int n, double spacing = 1.0, glm::dvec3 origin = glm::dvec3(0.0)) {
  GridGeometry g;
  g.dims = glm::ivec3(n);
  g.spacing = glm::dvec3(spacing);
  g.origin = origin;
  return g;
}

// Lighting that leaves colours untouched: ambient 1, no lights.
inline Lighting flat_lighting() {
  Lighting l;
  l.ambient = 1.0;
  l.diffuse = 0.0;
  l.specular = 0.0;
  return l;
}

// An anatomy-only isosurface scene over `volume`, owning the normals it needs.
struct IsoScene {
  std::unique_ptr<RenderVolume> volume;
  std::unique_ptr<NormalVolume> normals;
  std::unique_ptr<CellMasks> masks;
  std::unique_ptr<TransferMasks> transfer_masks;
  RenderScene scene;
  IsoScene(RenderVolume v, std::vector<IsoSurface> surfaces)
      : volume(std::make_unique<RenderVolume>(std::move(v))),
        normals(std::make_unique<NormalVolume>(NormalVolume::compute(*volume))) {
    scene.anatomy = volume.get();
    scene.anatomy_normals = normals.get();
    scene.anatomy_surfaces = std::move(surfaces);
    scene.lighting = flat_lighting();
    rebuild_masks();
  }
  // The per-cell masks for the surfaces and transfer function as they are now (the caster
  // ignores stale ones).
  void rebuild_masks() {
    std::vector<float> isovalues;
    for (const IsoSurface& s : scene.anatomy_surfaces) isovalues.push_back(s.value);
    masks = std::make_unique<CellMasks>(CellMasks::build(*volume, isovalues));
    scene.anatomy_masks = masks.get();
    transfer_masks =
        std::make_unique<TransferMasks>(TransferMasks::build(*volume, scene.transfer_function));
    scene.anatomy_transfer_masks = transfer_masks.get();
  }
};

}  // namespace vista::test
