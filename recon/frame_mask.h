// Which pixels of an ultrasound frame carry image: a clip rectangle and a fan sector (curved
// and phased-array probes), precomputed once per configuration as a per-pixel mask with each
// row's first and last inside pixel, so the paster's inner loop is one byte load per pixel.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <vector>

namespace vista::recon {

// Pixels [origin, origin + size) in MF image coordinates; a zero size means the whole frame.
struct ClipRectangle {
  glm::ivec2 origin{0};
  glm::ivec2 size{0};
};

// A sector with its apex at `origin_px`, opening downwards (towards +y) between two angles
// from the +y axis (negative to the marked side), cut to radii [radius_start, radius_stop].
// Pixel units, as PLUS's FanAnglesDeg, FanOriginPixel and FanRadius{Start,Stop}Pixel.
struct FanSector {
  bool enabled = false;
  glm::dvec2 angles_deg{0.0};
  glm::dvec2 origin_px{0.0};
  double radius_start_px = 0.0, radius_stop_px = 1e9;
};

class FrameMask {
 public:
  FrameMask() = default;
  // Throws InputError when the clip rectangle leaves no pixel of the frame.
  FrameMask(int width, int height, ClipRectangle clip = {}, FanSector fan = {});

  int width() const { return width_; }
  int height() const { return height_; }
  bool inside(int x, int y) const { return mask_[size_t(y) * size_t(width_) + size_t(x)] != 0; }
  const uint8_t* row(int y) const { return mask_.data() + size_t(y) * size_t(width_); }
  // The row's inside pixels lie in [first, last]; first > last for a row with none.
  int first(int y) const { return first_[size_t(y)]; }
  int last(int y) const { return last_[size_t(y)]; }
  // The clip rectangle as inclusive pixel bounds (what the output extent is computed from).
  glm::ivec2 clip_min() const { return clip_min_; }
  glm::ivec2 clip_max() const { return clip_max_; }
  size_t inside_count() const { return inside_count_; }

 private:
  int width_ = 0, height_ = 0;
  glm::ivec2 clip_min_{0}, clip_max_{-1};
  std::vector<uint8_t> mask_;
  std::vector<int> first_, last_;
  size_t inside_count_ = 0;
};

}  // namespace vista::recon
