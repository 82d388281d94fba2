// Frame timing for `vista bench`: medians over frames, display-ready (lines included).
#include "firmware-host/bench_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "firmware-host/session/scene_loader.h"
#include "render/lines.h"

namespace vista {

int run_bench(const std::string& scene_name, int width, int height, int threads, int frames,
              const FrameSettings& settings) {
  SceneDescription desc = load_scene_description(scene_name);
  LoadedScene scene = load_scene(desc);
  std::vector<Camera> cams = scene_cameras(scene, width, height);
  resolve_lights(scene, cams[0]);
  FrameRenderer renderer(threads);
  Frame frame;
  std::vector<double> t;
  for (int f = 0; f < frames; ++f) {
    const auto a = std::chrono::steady_clock::now();
    renderer.render(scene.render, cams[0], settings, frame);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  const double median = t[t.size() / 2];
  std::printf(
      "%s: %dx%d, %d threads, %d frames: median %.1f ms/frame (min %.1f, max %.1f), "
      "%.2f Mrays/s (%lld rays/frame)\n",
      desc.title.c_str(), width, height, renderer.threads(), frames, 1e3 * median, 1e3 * t.front(),
      1e3 * t.back(), double(renderer.stats().rays) / median / 1e6,
      static_cast<long long>(renderer.stats().rays));
  return 0;
}

// The standard table: per mode, coarse interactive frames (camera moving, 16 -> 4), fully
// refined frames (16 -> 1) and every-pixel frames, on 1 thread and on all, display-ready
// (lines drawn, resolved to RGB).
int run_bench_table(const std::string& scene_name, int width, int height, int frames) {
  SceneDescription desc = load_scene_description(scene_name);
  std::printf("%s, %dx%d, median of %d frames (%s)\n\n", desc.title.c_str(), width, height, frames,
              "vista bench --table");
  const int all = int(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("| mode | frame | rays/frame | 1 thread (ms) | %d threads (ms) | speed-up |\n", all);
  std::printf("|---|---|---|---|---|---|\n");
  for (RenderMode mode : {RenderMode::isosurface, RenderMode::dvr_shaded, RenderMode::mip}) {
    SceneDescription d = desc;
    d.mode = mode;
    if (mode != RenderMode::isosurface) d.cut_plane.reset();
    if (mode == RenderMode::dvr_shaded && d.transfer_points.empty()) continue;
    LoadedScene scene = load_scene(d);
    const Camera base = scene_cameras(scene, width, height)[0];
    resolve_lights(scene, base);
    const glm::dvec3 pivot = point_on_view_axis(base, glm::dvec3(0.0));
    for (int kind = 0; kind < 4; ++kind) {
      FrameSettings settings = kind == 2 ? FrameSettings::every_pixel() : FrameSettings{};
      if (kind == 0) settings.sampling.final_spacing = 4;
      if (kind == 3) settings.sampling.final_spacing = 16;
      double ms[2];
      int64_t rays = 0;
      for (int k = 0; k < 2; ++k) {
        FrameRenderer renderer(k == 0 ? 1 : all);
        Frame frame;
        std::vector<float> line_depth;
        std::vector<double> t;
        for (int f = 0; f <= frames; ++f) {
          const Camera cam =
              (kind == 0 || kind == 3) ? rotated_about(base, pivot, base.up, 0.003 * f) : base;
          const auto a = std::chrono::steady_clock::now();
          renderer.render(scene.render, cam, settings, frame);
          draw_lines(scene.lines, cam, frame.lattice, frame.spacing, frame.image, line_depth);
          renderer.resolve(frame, scene.render.background, frame.display);
          if (f > 0)  // the first frame pays for allocation
            t.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
        }
        std::sort(t.begin(), t.end());
        ms[k] = 1e3 * t[t.size() / 2];
        rays = renderer.stats().rays;
      }
      static const char* kMode[] = {"isosurface", "dvr", "shaded DVR", "MIP"};
      static const char* kKind[] = {"coarse (moving, 16 -> 4)", "refined (16 -> 1)", "every pixel",
                                    "coarsest (moving, 16 only)"};
      std::printf("| %s | %s | %lld | %.1f | %.1f | %.2f |\n", kMode[int(mode)], kKind[kind],
                  static_cast<long long>(rays), ms[0], ms[1], ms[0] / ms[1]);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace vista
