// `vista commission`: the re-runnable fitting step behind the machine file the engine loads.
#include "firmware-host/commission_command.h"

#include <chrono>
#include <cstdio>

#include "io/beam_model_file.h"
#include "io/measured_beam_data.h"
#include "sim/dose/commissioning.h"

namespace vista {

int run_commission(const std::string& data_dir, const std::string& output) {
  const MeasuredBeamData data = read_measured_beam_data(data_dir);
  std::fprintf(stderr, "commissioning on %zu depth doses and %zu profiles from %s\n",
               data.depth_doses.size(), data.profiles.size(), data_dir.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  CommissioningResult fit = commission(data);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fit.model.commissioned_from = "vista commission on " + data.source;
  std::printf("fit: %d iterations in %.1f s, rms residual %.3f %%\n", fit.iterations, seconds,
              fit.rms_residual);
  const BeamAgreement a = compare_with_measurements(fit.model, data);
  std::printf(
      "| curve | PDD error beyond dmax (%%) | dmax error (mm) | 80-20 penumbra error (mm) | "
      "in-field error (%%) |\n|---|---|---|---|---|\n");
  for (const CurveAgreement& c : a.curves)
    std::printf("| %s | %.2f | %.2f | %.2f | %.2f |\n", c.what.c_str(), c.max_error_pct,
                c.dmax_error_mm, c.penumbra_error_mm, c.in_field_error_pct);
  std::printf("output factor 5x5 / 10x10 at 10 cm, SSD 90: model %.4f, measured %.4f\n",
              a.output_factor_5x5,
              data.factors.count("output_factor_5x5_rel_10x10")
                  ? data.factors.at("output_factor_5x5_rel_10x10")
                  : 0.0);
  std::printf("calibration: %.6g Gy/MU scale\n", fit.model.gy_per_mu);
  if (!output.empty()) {
    write_beam_model(output, fit.model);
    std::fprintf(stderr, "wrote %s\n", output.c_str());
  }
  return 0;
}

}  // namespace vista
