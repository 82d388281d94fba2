// Renders a frame as square tiles handed to a fixed pool of worker threads.
#pragma once

#include <atomic>
#include <thread>
#include <vector>

#include "render/framebuffer.h"
#include "render/ray_caster.h"

namespace vista {

// Workers are started once and wait on an atomic between frames, so a frame neither
// allocates nor takes a lock. Every pixel's ray is independent of the tiling and of which
// thread casts it, so the image is the same for any thread count.
class TileRenderer {
 public:
  explicit TileRenderer(int threads = 0, int tile_size = 32);  // 0: one per hardware thread
  ~TileRenderer();
  TileRenderer(const TileRenderer&) = delete;
  TileRenderer& operator=(const TileRenderer&) = delete;

  // The framebuffer must already have the camera's size.
  void render(const RenderScene& scene, const Camera& camera, Framebuffer& fb);
  int threads() const { return int(workers_.size()) + 1; }

 private:
  void work();
  void worker_loop();

  int tile_size_;
  RayCaster caster_;
  Framebuffer* fb_ = nullptr;
  const Camera* camera_ = nullptr;
  int tiles_x_ = 0, tiles_total_ = 0;
  std::atomic<int> next_tile_{0};
  std::atomic<int> busy_{0};
  std::atomic<uint32_t> frame_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

}  // namespace vista
