// Per-pixel ray results: premultiplied colour, a depth, and a short visibility function for
// compositing lines after ray casting.
#pragma once

#include <cmath>
#include <glm/glm.hpp>
#include <vector>

namespace vista {

// Accumulated colour and opacity in front of depth t, recorded as the ray composites. Lines
// drawn later look up what lies in front of them.
struct VisibilityKnot {
  float t;
  float alpha;      // accumulated opacity up to and including t
  glm::vec3 color;  // accumulated premultiplied colour up to and including t
};
inline constexpr int kVisibilityKnots = 4;

struct PixelResult {
  glm::vec3 color{0.0f};  // premultiplied
  float alpha = 0.0f;
  float depth = INFINITY;  // where accumulated opacity first reaches 0.5
  float mip_value = -INFINITY;
  int knot_count = 0;
  VisibilityKnot knots[kVisibilityKnots];
};

struct Framebuffer {
  int width = 0, height = 0;
  std::vector<PixelResult> pixels;
  void resize(int w, int h) {
    width = w;
    height = h;
    pixels.assign(size_t(w) * h, PixelResult{});
  }
  PixelResult& at(int x, int y) { return pixels[size_t(y) * width + x]; }
  const PixelResult& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

}  // namespace vista
