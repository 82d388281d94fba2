// Casts one ray through the scene: isosurfaces by exact root finding, DVR, MIP, polygons.
#pragma once

#include <memory>

#include "render/camera.h"
#include "render/pixel_result.h"
#include "render/ray_counters.h"
#include "render/render_scene.h"

namespace vista {

class RayCaster {
 public:
  RayCaster();
  // Per-frame set-up: rebuilds the shading table for the frame's lights and view, and
  // precomputes what every ray shares. The scene and camera must outlive the frame.
  void begin_frame(const RenderScene& scene, const Camera& camera);
  // The same, leaving the shading table to the caller's workers: returns true when the table
  // must be rebuilt, by calling build_table_part(p, n) for every p in [0, n) before casting.
  bool begin_frame_deferred(const RenderScene& scene, const Camera& camera);
  void build_table_part(int part, int parts) { table_->rebuild_part(part, parts); }
  // Thread-safe after begin_frame; allocates nothing.
  PixelResult cast(const Ray& ray) const { return cast_impl<false>(ray, nullptr); }
  // The same, adding what the ray cost to `counters` (one thread's own).
  PixelResult cast(const Ray& ray, RayCounters& counters) const {
    return cast_impl<true>(ray, &counters);
  }

  const RenderScene& scene() const { return *scene_; }
  const Camera& camera() const { return *camera_; }

 private:
  // Counting is compiled out of the frames that are timed.
  template <bool kCount>
  PixelResult cast_impl(const Ray& ray, RayCounters* counters) const;

  const RenderScene* scene_ = nullptr;
  const Camera* camera_ = nullptr;
  std::unique_ptr<ShadingTable> table_;
  uint32_t visible_structures_ = 0;
  bool cut_away_ = false;
  double eye_side_ = 0.0;  // sign of the eye's distance to the cut plane
};

}  // namespace vista
