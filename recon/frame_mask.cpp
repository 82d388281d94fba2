// Rasterises the clip rectangle and the fan sector into a per-pixel mask.
#include "recon/frame_mask.h"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace vista::recon {

FrameMask::FrameMask(int width, int height, ClipRectangle clip, FanSector fan)
    : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw InputError("frame", "frame size " + std::to_string(width) + " x " +
                                  std::to_string(height) + " has no pixels");
  glm::ivec2 lo(0), hi(width - 1, height - 1);
  if (clip.size.x > 0 && clip.size.y > 0) {
    lo = glm::max(lo, clip.origin);
    hi = glm::min(hi, clip.origin + clip.size - 1);
  }
  if (lo.x > hi.x || lo.y > hi.y)
    throw InputError("ClipRectangle",
                     "origin (" + std::to_string(clip.origin.x) + ", " +
                         std::to_string(clip.origin.y) + ") size (" + std::to_string(clip.size.x) +
                         ", " + std::to_string(clip.size.y) + ") leaves no pixel of a " +
                         std::to_string(width) + " x " + std::to_string(height) + " frame");
  clip_min_ = lo;
  clip_max_ = hi;
  mask_.assign(size_t(width) * size_t(height), 0);
  first_.assign(size_t(height), width);
  last_.assign(size_t(height), -1);
  double t0 = std::tan(fan.angles_deg.x * M_PI / 180.0),
         t1 = std::tan(fan.angles_deg.y * M_PI / 180.0);
  if (t0 > t1) std::swap(t0, t1);
  const double r0 = fan.radius_start_px * fan.radius_start_px;
  const double r1 = fan.radius_stop_px * fan.radius_stop_px;
  for (int y = lo.y; y <= hi.y; ++y)
    for (int x = lo.x; x <= hi.x; ++x) {
      if (fan.enabled) {
        const double dx = x - fan.origin_px.x, dy = y - fan.origin_px.y, r = dx * dx + dy * dy;
        // x/y against the tangents, written without the division so the apex row is exact.
        if (dy <= 0 || dx < t0 * dy || dx > t1 * dy || r < r0 || r > r1) continue;
      }
      mask_[size_t(y) * size_t(width) + size_t(x)] = 1;
      first_[size_t(y)] = std::min(first_[size_t(y)], x);
      last_[size_t(y)] = x;
      ++inside_count_;
    }
}

}  // namespace vista::recon
