// The dose engine's accuracy knobs against time: beam's-eye-view depth-table ray spacing and
// step, and tabulated against closed-form apertures, on the 1-million-voxel thorax with three
// beams; error against a fine reference (rays 0.55 mm apart, 0.5 mm steps, 120 mm margin).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "bench/thorax_phantom.h"

namespace {

using namespace vista;

struct Result {
  double ms, max_pct, mean_pct;
};

Result measure(const DoseEngineSettings& s, const std::vector<float>& ref, float top) {
  DoseEngine e(machine(), thorax(), thorax().geometry, s);
  std::vector<double> times;
  std::vector<Beam> beams = three_beams();
  for (int run = 0; run < 5; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    e.set_beams(beams);
    times.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    // Moved and back, so every run recomputes all three beams.
    for (Beam& b : beams) b.gantry_deg += run % 2 == 0 ? 1e-9 : -1e-9;
  }
  std::sort(times.begin(), times.end());
  e.set_beams(three_beams());
  double worst = 0, sum = 0;
  size_t n = 0;
  for (size_t v = 0; v < ref.size(); ++v) {
    const double d = std::abs(double(e.total()[v]) - double(ref[v]));
    worst = std::max(worst, d);
    if (ref[v] > 0.2f * top) sum += d, ++n;
  }
  return {times[2], 100.0 * worst / top, n ? 100.0 * sum / double(n) / top : 0.0};
}

}  // namespace

int main() {
  DoseEngineSettings fine;
  fine.threads = 2;
  fine.bev_ray_spacing_mm = 0.55;
  fine.scatter_margin_mm = 120.0;
  fine.bev_step_mm = 0.5;
  std::fprintf(stderr, "dose_knobs: computing the reference (0.55 mm rays, 0.5 mm steps)...\n");
  DoseEngine reference(machine(), thorax(), thorax().geometry, fine);
  reference.set_beams(three_beams());
  const std::vector<float> ref = reference.total();
  const float top = *std::max_element(ref.begin(), ref.end());

  std::printf(
      "Dose engine knobs, 100^3 thorax at 3 mm, three beams, 2 threads; error against "
      "rays 0.55 mm apart, 0.5 mm steps, 120 mm margin, in %% of the maximum (%.3f Gy); mean over "
      "voxels above 20 %%; median of 5 full updates\n\n",
      double(top));
  std::printf(
      "| depth-table ray spacing (mm) | step (mm) | full update (ms) | max error (%%) | mean "
      "error (%%) |\n|---|---|---|---|---|\n");
  for (double spacing : {4.4, 2.9, 2.2, 1.5})
    for (double step : {1.0, 2.0, 3.0, 4.0}) {
      DoseEngineSettings s;
      s.threads = 2;
      s.bev_ray_spacing_mm = spacing;
      s.bev_step_mm = step;
      const Result r = measure(s, ref, top);
      std::printf("| %.1f | %.0f | %.0f | %.3f | %.4f |\n", spacing, step, r.ms, r.max_pct,
                  r.mean_pct);
      std::fflush(stdout);
    }
  std::printf(
      "\n| scatter margin of the depth table (mm), rays 2.2 mm apart | full update (ms) | max "
      "error (%%) | mean error (%%) |\n|---|---|---|---|\n");
  for (double margin : {40.0, 60.0, 90.0, 120.0}) {
    DoseEngineSettings s;
    s.threads = 2;
    s.scatter_margin_mm = margin;
    const Result r = measure(s, ref, top);
    std::printf("| %.0f | %.0f | %.3f | %.4f |\n", margin, r.ms, r.max_pct, r.mean_pct);
    std::fflush(stdout);
  }
  std::printf(
      "\n| lateral model (defaults) | full update (ms) | max error (%%) | mean error "
      "(%%) |\n|---|---|---|---|\n");
  const char* names[] = {"tabulated apertures, SIMD lanes (float)",
                         "tabulated apertures, scalar loop (double)", "closed form per voxel"};
  for (int mode = 0; mode < 3; ++mode) {
    DoseEngineSettings s;
    s.threads = 2;
    s.tabulate_apertures = mode < 2;
    s.vector_kernel = mode == 0;
    const Result r = measure(s, ref, top);
    std::printf("| %s | %.0f | %.3f | %.4f |\n", names[mode], r.ms, r.max_pct, r.mean_pct);
  }
  return 0;
}
