// `vista dose`: plan or scene beams, segment by segment, through the dose engine to a file.
#include "firmware-host/dose_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "firmware-host/session/dose_inputs.h"
#include "io/beam_model_file.h"
#include "io/metaimage.h"
#include "sim/dose/dose_engine.h"

namespace vista {

int run_dose(const DoseCommand& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<PhotonBeamParameters> machines = read_machines(c.machines);
  if (c.scene.empty() && (c.ct.empty() || c.plan.empty()))
    throw InputError("vista dose", "give --ct and --plan, or --scene");
  DoseInputs in = load_dose_inputs({c.ct, c.plan, c.scene, c.every_control_point});
  const ScalarVolume& ct = in.ct;
  const auto& parts = in.beams;
  const GridGeometry grid = dose_grid_over(ct.geometry, c.spacing_mm);
  std::fprintf(stderr, "dose grid %d x %d x %d at %.3g mm; %zu beam segments\n", grid.dims.x,
               grid.dims.y, grid.dims.z, c.spacing_mm, parts.size());
  DoseEngineSettings settings;
  settings.threads = c.threads;
  DoseEngine engine(machines, ct, grid, settings);
  for (const auto& p : parts)  // before any segment is computed
    if (const std::string why = engine.cannot_compute(p.beam); !why.empty())
      throw InputError(c.plan.empty() ? c.scene : c.plan,
                       why + "; add a machine file for that energy with --machine");
  std::vector<float> dose(size_t(grid.voxel_count()), 0.0f);
  for (size_t k = 0; k < parts.size(); ++k) {
    engine.accumulate(parts[k].beam, parts[k].mu, dose);
    if ((k + 1) * 10 / parts.size() != k * 10 / parts.size() || k + 1 == parts.size())
      std::fprintf(stderr, "segments: %zu / %zu\n", k + 1, parts.size());
  }
  ScalarVolume out;
  out.geometry = grid;
  float top = 0.0f;
  size_t at = 0;
  for (size_t n = 0; n < dose.size(); ++n)
    if (dose[n] > top) top = dose[n], at = n;
  out.voxels = std::move(dose);
  write_metaimage(c.output, out);
  const glm::dvec3 p = grid.patient_from_linear(at);
  std::printf("wrote %s: maximum %.3f Gy at (%.1f, %.1f, %.1f) mm; %.1f s\n", c.output.c_str(), top,
              p.x, p.y, p.z,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace vista
