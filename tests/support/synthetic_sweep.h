// A synthetic tracked sweep across a smooth phantom of known grey levels, with its PLUS
// configuration (a sheared ImageToProbe with the pixel scale), in memory or written to files.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>

#include "io/plus_config.h"
#include "io/plus_sequence.h"

namespace vista::test {

// A smooth phantom (grey levels in the reference frame) and a sweep across it.
inline double phantom(const glm::dvec3& p) {
  return 120.0 + 60.0 * std::sin(p.x / 6.0) * std::cos(p.y / 9.0) + 1.5 * p.z;
}

struct Sweep {
  PlusSequence sequence;
  PlusConfig config;
};

// The image plane (x, y) moves 20 mm along its normal z in 81 frames with a slight rocking tilt.
// Pixels are 0.2 mm; ImageToProbe carries that scale and a small shear. Frame images are taken at
// the true pose at video time + lag_s; the recorded transforms are the poses at the frame
// timestamps.
inline Sweep make_sweep(double lag_s, bool damage, int frames = 81, double step_s = 0.0125) {
  Sweep w;
  PlusSequence& s = w.sequence;
  s.width = 120;
  s.height = 100;
  s.image_orientation = "MF";
  glm::dmat4 image_to_probe(1.0);
  image_to_probe[0][0] = 0.2;
  image_to_probe[1][1] = 0.2;
  image_to_probe[1][0] = 0.004;  // shear: never orthonormalised
  w.config.transforms.push_back({"Image", "Probe", image_to_probe});
  PlusVolumeReconstruction v;
  v.output_spacing = glm::dvec3(0.5);
  v.interpolation = "LINEAR";
  w.config.reconstruction = v;
  const glm::dmat4 reference_to_tracker = glm::translate(glm::dmat4(1.0), {-10, 20, 300});
  auto probe_to_reference = [](double t) {
    // 20 mm/s along z, rocking +-3 degrees about x at 1 Hz.
    return glm::translate(glm::dmat4(1.0), {5.0, -3.0, 20.0 * t}) *
           glm::rotate(glm::dmat4(1.0), glm::radians(3.0 * std::sin(2 * M_PI * t)),
                       glm::dvec3(1, 0, 0));
  };
  const int n = frames;
  s.pixels.resize(size_t(n) * 120 * 100);
  for (int k = 0; k < n; ++k) {
    const double t = k * step_s;
    PlusFrame f;
    f.timestamp_s = 1000.0 + t;
    if (damage && k == 41) f.timestamp_s = s.frames.back().timestamp_s;  // duplicate timestamp
    const glm::dmat4 image_pose = probe_to_reference(t + lag_s) * image_to_probe;
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const double g = phantom(glm::dvec3(image_pose * glm::dvec4(x, y, 0, 1)));
        s.pixels[(size_t(k) * 100 + size_t(y)) * 120 + size_t(x)] =
            uint8_t(std::clamp(std::lround(g), 0l, 255l));
      }
    glm::dmat4 probe_to_tracker = reference_to_tracker * probe_to_reference(t);
    if (damage) {
      // Round-off as exported files have it: 1e-4 off orthonormal.
      probe_to_tracker[0][1] += 1e-4;
      probe_to_tracker[2][0] -= 1e-4;
    }
    f.transforms["ProbeToTracker"] = {probe_to_tracker, true};
    f.transforms["ReferenceToTracker"] = {reference_to_tracker, true};
    if (damage && k == 20) f.transforms["ProbeToTracker"] = {glm::dmat4(1.0), false};
    s.frames.push_back(f);
  }
  return w;
}

// Writes the sweep as `name`.igs.mha and `name`.xml (a PLUS configuration with its
// ImageToProbe and VolumeReconstruction) into `dir`; returns the two paths.
inline std::pair<std::filesystem::path, std::filesystem::path> write_sweep(
    const Sweep& w, const std::filesystem::path& dir, const std::string& name) {
  std::filesystem::create_directories(dir);
  const auto seq = dir / (name + ".igs.mha"), xml = dir / (name + ".xml");
  write_plus_sequence(seq, w.sequence);
  std::ofstream out(xml);
  out << "<PlusConfiguration version=\"2.1\">\n  <CoordinateDefinitions>\n";
  for (const PlusTransformDefinition& t : w.config.transforms) {
    out << "    <Transform From=\"" << t.from << "\" To=\"" << t.to << "\" Matrix=\"";
    char num[40];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        std::snprintf(num, sizeof num, "%.17g ", t.matrix[c][r]);
        out << num;
      }
    out << "\"/>\n";
  }
  const PlusVolumeReconstruction& v = *w.config.reconstruction;
  out << "  </CoordinateDefinitions>\n  <VolumeReconstruction OutputSpacing=\""
      << v.output_spacing.x << " " << v.output_spacing.y << " " << v.output_spacing.z
      << "\" Interpolation=\"" << v.interpolation << "\" CompoundingMode=\"" << v.compounding
      << "\" FillHoles=\"OFF\"/>\n</PlusConfiguration>\n";
  return {seq, xml};
}

}  // namespace vista::test
