// PLUS toolkit sequence files (.igs.mha): tracked ultrasound frames (8-bit images) with, per
// frame, a timestamp, an image status and named transforms ("ProbeToTracker", ...) with status.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

namespace vista {

struct PlusTransform {
  glm::dmat4 matrix{1.0};  // as stored: never orthonormalised (calibrations may carry shear)
  bool valid = true;       // the field's Status is OK
};

struct PlusFrame {
  double timestamp_s = 0;
  bool image_valid = true;
  std::map<std::string, PlusTransform>
      transforms;  // "ProbeToTracker" (the "Transform" suffix dropped)
};

struct PlusSequence {
  int width = 0, height = 0;
  std::string image_orientation;  // UltrasoundImageOrientation, e.g. "MFA"
  std::vector<uint8_t> pixels;    // frames x height x width, row-major
  std::vector<PlusFrame> frames;

  std::span<const uint8_t> frame_pixels(size_t k) const {
    return std::span(pixels).subspan(k * size_t(width) * size_t(height),
                                     size_t(width) * size_t(height));
  }
};

// Throws InputError naming the file and the frame or field at fault: 8-bit scalar images only,
// every frame needs a Timestamp, timestamps must not go backwards.
PlusSequence read_plus_sequence(const std::filesystem::path& path);
// Writes the frames, timestamps and transforms in the same layout (zlib-compressed pixels).
void write_plus_sequence(const std::filesystem::path& path, const PlusSequence& s);

}  // namespace vista
