// Accuracy against time for the DVR step size: each step's image is compared with a
// reference rendered at a tenth of the finest step, and timed. Prints a Markdown table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/scene_file.h"

using namespace vista;

namespace {

double seconds_per_frame(LoadedScene& scene, const Camera& cam, FrameRenderer& r, Frame& fb) {
  std::vector<double> t;
  for (int i = 0; i < 5; ++i) {
    const auto a = std::chrono::steady_clock::now();
    r.render(scene.render, cam, FrameSettings{{1, 1}}, fb);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[2];  // median of five
}

}  // namespace

int main() {
  SceneDescription d = parse_scene(builtin_scene("demo"), "demo.toml");
  d.mode = RenderMode::dvr_shaded;
  d.cut_plane.reset();
  LoadedScene scene = load_scene(d);
  const auto cams = scene_cameras(scene, 640, 512);
  resolve_lights(scene, cams[0]);
  FrameRenderer renderer(0);
  Frame ref, fb;
  scene.render.dvr_step_mm = 0.025f;
  renderer.render(scene.render, cams[0], FrameSettings{{1, 1}}, ref);
  std::printf(
      "| DVR step (mm) | frame time (ms) | RMS error (8-bit levels) | max error | PSNR (dB) |\n");
  std::printf("|---|---|---|---|---|\n");
  for (float step : {0.25f, 0.5f, 1.0f, 2.0f, 4.0f}) {
    scene.render.dvr_step_mm = step;
    const double t = seconds_per_frame(scene, cams[0], renderer, fb);
    double se = 0.0, worst = 0.0;
    const size_t n = size_t(fb.image.width) * fb.image.height;
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        const double e = 255.0 * double(fb.image.rgba[i][c] - ref.image.rgba[i][c]);
        se += e * e;
        worst = std::max(worst, std::abs(e));
      }
    const double rms = std::sqrt(se / (3.0 * double(n)));
    std::printf("| %.2f | %.1f | %.3f | %.1f | %.1f |\n", double(step), 1000.0 * t, rms, worst,
                20.0 * std::log10(255.0 / std::max(rms, 1e-9)));
  }
  return 0;
}
