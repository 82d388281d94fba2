// Tile scheduling: first come, first served over an atomic tile counter.
#include "render/tile_renderer.h"

#include <algorithm>

#include "core/error.h"

namespace vista {

TileRenderer::TileRenderer(int threads, int tile_size) : tile_size_(tile_size) {
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { worker_loop(); });
}

TileRenderer::~TileRenderer() {
  stop_.store(true);
  frame_.fetch_add(1);
  frame_.notify_all();
  for (auto& w : workers_) w.join();
}

void TileRenderer::worker_loop() {
  uint32_t seen = 0;
  for (;;) {
    frame_.wait(seen);
    seen = frame_.load();
    if (stop_.load()) return;
    work();
    if (busy_.fetch_sub(1) == 1) busy_.notify_all();
  }
}

void TileRenderer::work() {
  const Camera& cam = *camera_;
  for (;;) {
    const int tile = next_tile_.fetch_add(1);
    if (tile >= tiles_total_) return;
    const int x0 = (tile % tiles_x_) * tile_size_, y0 = (tile / tiles_x_) * tile_size_;
    const int x1 = std::min(x0 + tile_size_, fb_->width),
              y1 = std::min(y0 + tile_size_, fb_->height);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) fb_->at(x, y) = caster_.cast(cam.ray(x + 0.5, y + 0.5));
  }
}

void TileRenderer::render(const RenderScene& scene, const Camera& camera, Framebuffer& fb) {
  if (fb.width != camera.width || fb.height != camera.height)
    throw InputError("render", "framebuffer and camera sizes differ");
  caster_.begin_frame(scene, camera);
  fb_ = &fb;
  camera_ = &camera;
  tiles_x_ = (fb.width + tile_size_ - 1) / tile_size_;
  tiles_total_ = tiles_x_ * ((fb.height + tile_size_ - 1) / tile_size_);
  next_tile_.store(0);
  busy_.store(int(workers_.size()));
  frame_.fetch_add(1);
  frame_.notify_all();
  work();
  // Wait for the workers to finish their last tiles.
  for (int b = busy_.load(); b != 0; b = busy_.load()) busy_.wait(b);
}

}  // namespace vista
