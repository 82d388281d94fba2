// Directional lighting (Lambert diffuse + Blinn specular) and the per-frame shading table.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <vector>

#include "render/normals.h"

namespace vista {

struct DirectionalLight {
  glm::dvec3 direction{0.0, 0.0, -1.0};  // direction the light travels, patient space
  double intensity = 1.0;
};

struct Lighting {
  std::vector<DirectionalLight> lights;
  double ambient = 0.15;
  double diffuse = 0.85;
  double specular = 0.35;
  double shininess = 24.0;
};

struct ShadeTerms {
  float diffuse = 0;   // multiplies the surface colour (ambient included)
  float specular = 0;  // added as white
};

// Shading of a surface whose normal (unit, towards the viewer) is n, seen along view_dir.
ShadeTerms shade(const Lighting& lighting, const glm::dvec3& n, const glm::dvec3& view_dir);

// Built at the start of each frame for the frame's lights and view direction, so anatomy
// shading per sample is a table lookup. Each code holds the terms for the gradient
// direction and for its opposite, since which side faces the viewer is known only per ray.
// Lights handled by the table's fast path; more fall back to shade() per entry.
inline constexpr int kMaxTableLights = 8;

class ShadingTable {
 public:
  struct Entry {
    ShadeTerms along;     // normal = decoded gradient direction
    ShadeTerms opposite;  // normal = minus it
  };
  static_assert(sizeof(Entry) == 4 * sizeof(float), "terms() reads entries as four floats");
  ShadingTable() : entries_(kNormalTableSize) {}
  void rebuild(const Lighting& lighting, const glm::dvec3& view_dir);
  // The same in parts, so a frame's workers can share it: prepare, then every part once.
  // prepare returns false when the table already holds these lights and view (nothing to do).
  bool prepare(const Lighting& lighting, const glm::dvec3& view_dir);
  void rebuild_part(int part, int parts);
  const Entry& operator[](uint16_t code) const { return entries_[code]; }
  // Entry `code` as four floats (along's diffuse and specular, then opposite's), for SIMD
  // gathers.
  const float* terms() const { return &entries_[0].along.diffuse; }

 private:
  std::vector<Entry> entries_;
  Lighting lighting_;
  glm::dvec3 view_dir_{0.0};
  bool valid_ = false;
};

}  // namespace vista
