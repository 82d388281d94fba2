// The dose benchmarks' patient: a 1-million-voxel thorax-like phantom (100^3 at 3 mm: water,
// lungs, a spine), the commissioned 6 MV machine, and three 8 x 8 cm beams of 100 MU.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "io/beam_model_file.h"
#include "sim/dose/dose_engine.h"
#include "sim/dose/photon_beam_model.h"

namespace vista {

inline const ScalarVolume& thorax() {
  static const ScalarVolume v = [] {
    ScalarVolume s;
    s.geometry.dims = glm::ivec3(100);
    s.geometry.spacing = glm::dvec3(3.0);
    s.geometry.origin = glm::dvec3(-148.5);
    std::vector<float> hu(1000000);
    size_t n = 0;
    for (int k = 0; k < 100; ++k)
      for (int j = 0; j < 100; ++j)
        for (int i = 0; i < 100; ++i, ++n) {
          const glm::dvec3 p = s.geometry.patient_from_index({i, j, k});
          const double body = std::pow(p.x / 140, 2) + std::pow(p.y / 110, 2);
          const double lung_l = std::pow((p.x - 55) / 40, 2) + std::pow(p.y / 60, 2);
          const double lung_r = std::pow((p.x + 55) / 40, 2) + std::pow(p.y / 60, 2);
          const double spine = std::pow(p.x / 15, 2) + std::pow((p.y - 70) / 15, 2);
          hu[n] = body > 1                     ? -1000.f
                  : (lung_l < 1 || lung_r < 1) ? -750.f
                  : spine < 1                  ? 700.f
                                               : 20.f;
        }
    s.voxels = std::move(hu);
    return s;
  }();
  return v;
}

inline PhotonBeamParameters machine() {
  return read_beam_model(std::string(VISTA_SOURCE_DIR) + "/sim/dose/machines/elekta_6mv.toml");
}

inline std::vector<Beam> three_beams() {
  std::vector<Beam> b(3, square_field(80));
  b[0].gantry_deg = 0, b[1].gantry_deg = 120, b[2].gantry_deg = 240;
  for (Beam& x : b) x.weight = 100;
  return b;
}

}  // namespace vista
