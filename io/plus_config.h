// PLUS toolkit device-set configuration files (XML): the coordinate definitions (fixed
// transforms such as the ImageToProbe calibration) and the VolumeReconstruction element.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace vista {

struct PlusTransformDefinition {
  std::string from, to;  // maps `from` coordinates into `to` (PLUS "FromToTo")
  glm::dmat4 matrix{1.0};
};

// One HoleFillingElement: Type GAUSSIAN, GAUSSIAN_ACCUMULATION, DISTANCE_WEIGHT_INVERSE,
// NEAREST_NEIGHBOR (Size, Stdev, MinimumKnownVoxelsRatio) or STICK (StickLengthLimit,
// NumberOfSticksToUse).
struct PlusHoleFillingElement {
  std::string type;
  int size = 3;
  double stdev = 1.0, minimum_known_ratio = 0.0;
  int stick_length_limit = 0, sticks_to_use = 1;
};

struct PlusVolumeReconstruction {
  std::string image_frame = "Image", reference_frame = "Reference";
  glm::dvec3 output_spacing{1.0};
  std::optional<glm::dvec3> output_origin;
  std::optional<std::array<int, 6>> output_extent;  // i0 i1 j0 j1 k0 k1, inclusive
  glm::ivec2 clip_origin{0}, clip_size{0};          // zero size: no clipping
  bool fan = false;                                 // FanAnglesDeg given with a non-zero angle
  glm::dvec2 fan_angles_deg{0.0}, fan_origin_px{0.0};
  double fan_radius_start_px = 0.0, fan_radius_stop_px = 1e9;
  std::string interpolation = "LINEAR";  // LINEAR or NEAREST_NEIGHBOR
  std::string compounding = "MEAN";      // MEAN, MAXIMUM or LATEST
  bool fill_holes = false;
  std::vector<PlusHoleFillingElement> hole_filling;
  int threads = 1;        // NumberOfThreads; 0 in PLUS means "as many as cores"
  int skip_interval = 1;  // use every n-th frame
};

struct PlusConfig {
  std::vector<PlusTransformDefinition> transforms;
  std::optional<PlusVolumeReconstruction> reconstruction;
  // The fixed transform `from` -> `to`, or null.
  const glm::dmat4* transform(std::string_view from, std::string_view to) const;
};

// Throws InputError naming `where`, the line and the element or attribute at fault.
PlusConfig parse_plus_config(std::string_view xml, const std::string& where);
PlusConfig read_plus_config(const std::filesystem::path& path);

}  // namespace vista
