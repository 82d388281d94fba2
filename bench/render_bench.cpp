// Google Benchmark: frame time of the built-in demo per rendering mode and thread count.
#include <benchmark/benchmark.h>

#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/scene_file.h"

namespace {

using namespace vista;

LoadedScene& demo_scene(RenderMode mode) {
  static LoadedScene scenes[4];
  static bool loaded[4] = {};
  const int m = int(mode);
  if (!loaded[m]) {
    SceneDescription d = parse_scene(builtin_scene("demo"), "demo.toml");
    d.mode = mode;
    if (mode == RenderMode::dvr || mode == RenderMode::dvr_shaded) {
      d.cut_plane.reset();
    }
    scenes[m] = load_scene(d);
    loaded[m] = true;
  }
  return scenes[m];
}

void BM_DemoFrame(benchmark::State& state) {
  const RenderMode mode = RenderMode(state.range(0));
  LoadedScene& scene = demo_scene(mode);
  const auto cams = scene_cameras(scene, 640, 512);
  resolve_lights(scene, cams[0]);
  FrameRenderer renderer(int(state.range(1)));
  Frame fb;
  for (auto _ : state) {
    renderer.render(scene.render, cams[0], FrameSettings{{1, 1}}, fb);
    benchmark::DoNotOptimize(fb.image.rgba.data());
  }
  state.counters["rays/s"] = benchmark::Counter(double(640 * 512) * double(state.iterations()),
                                                benchmark::Counter::kIsRate);
}

// Modes: 0 isosurface, 1 dvr, 2 dvr_shaded, 3 mip; threads 1 and 2.
BENCHMARK(BM_DemoFrame)
    ->ArgsProduct({{0, 2, 3}, {1, 2}})
    ->ArgNames({"mode", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
