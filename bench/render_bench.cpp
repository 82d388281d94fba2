// Google Benchmark: CThead at 640 x 512 (the demo where the data is absent). Per mode, a
// coarse interactive frame (moving camera, 16 -> 4) and the fully refined adaptive frame
// (still camera, 16 -> 1), on 1 and 2 threads; the every-pixel frame as the peer; the
// skipping structure's rebuild; Highway against the scalar min/max.
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "bench/bench_support.h"
#include "render/lines.h"
#include "render/simd_minmax.h"

namespace {

using namespace vista;

LoadedScene& scene_for(RenderMode mode) {
  static std::map<int, LoadedScene> scenes;
  auto it = scenes.find(int(mode));
  if (it == scenes.end()) it = scenes.emplace(int(mode), bench::load_bench_scene(mode)).first;
  return it->second;
}

enum Frames { kCoarse = 0, kRefined = 1, kEveryPixel = 2 };

// A frame as the display gets it: rays, resampling, lines at full resolution.
void BM_Frame(benchmark::State& state) {
  const RenderMode mode = RenderMode(state.range(0));
  const int kind = int(state.range(1));
  LoadedScene& scene = scene_for(mode);
  const Camera base = scene_cameras(scene, 640, 512)[0];
  resolve_lights(scene, base);
  FrameRenderer renderer(int(state.range(2)));
  FrameSettings settings = kind == kEveryPixel ? FrameSettings::every_pixel() : FrameSettings{};
  if (kind == kCoarse) settings.sampling.final_spacing = 4;
  const glm::dvec3 pivot = base.eye + base.forward * glm::dot(-base.eye, base.forward);
  Frame frame;
  LineDepth line_depth;
  int64_t rays = 0, i = 0;
  for (auto _ : state) {
    // Interactive frames move: a new view each frame, so the shading table is rebuilt too.
    const Camera cam =
        kind == kCoarse ? rotated_about(base, pivot, base.up, 0.003 * double(i++ % 100)) : base;
    renderer.render(scene.render, cam, settings, frame);
    draw_lines(scene.lines, cam, frame.lattice, frame.spacing, frame.image, line_depth);
    rays += renderer.stats().rays;
    benchmark::DoNotOptimize(frame.image.rgba.data());
  }
  state.counters["rays/frame"] = double(rays) / double(state.iterations());
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

// Modes: 0 isosurface (skin, bone, target, 2 dose levels, cut plane, beams), 2 shaded DVR,
// 3 MIP. Frames: 0 coarse, 1 refined, 2 every pixel. Threads 1 and 2.
BENCHMARK(BM_Frame)
    ->ArgsProduct({{0, 2, 3}, {kCoarse, kRefined, kEveryPixel}, {1, 2}})
    ->ArgNames({"mode", "frame", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.5);

// The seed's load balancing measured (its 10-20 %): the fully refined adaptive frame on all
// threads with regions costliest first (0, the default), regions in index order (1) and scan
// lines level by level (2). The frame before each timed one sets the costs the order uses.
void BM_WorkOrder(benchmark::State& state) {
  LoadedScene& scene = scene_for(RenderMode::isosurface);
  const Camera cam = scene_cameras(scene, 640, 512)[0];
  resolve_lights(scene, cam);
  FrameRenderer renderer(0);
  FrameSettings settings;
  if (state.range(0) == 2) settings.scheme = WorkScheme::scan_lines;
  renderer.set_costliest_first(state.range(0) == 0);
  Frame frame;
  renderer.render(scene.render, cam, settings, frame);
  for (auto _ : state) {
    renderer.render(scene.render, cam, settings, frame);
    benchmark::DoNotOptimize(frame.image.rgba.data());
  }
}
BENCHMARK(BM_WorkOrder)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("order")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// What an isovalue change costs: nothing is precomputed per isovalue (bricks keep their
// min/max, tested against the isovalues as rays visit them), so the first frame after a
// change costs the same as any other. What does get rebuilt is the bricked copy and its
// min/max when the data changes (a new dose): timed here over the whole anatomy volume.
void BM_BrickMinMaxRebuild(benchmark::State& state) {
  LoadedScene& scene = scene_for(RenderMode::isosurface);
  const RenderVolume& v = *scene.render.anatomy;
  const std::vector<float> voxels = v.linear();
  for (auto _ : state) {
    RenderVolume rebuilt(v.geometry(), voxels);
    benchmark::DoNotOptimize(rebuilt.bricks().lo.data());
  }
  state.counters["voxels/s"] = benchmark::Counter(
      double(v.geometry().voxel_count()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BrickMinMaxRebuild)->Unit(benchmark::kMillisecond)->UseRealTime();

// A dose slice arrives: only its planes of the bricked copy and the bricks reading it are
// recomputed.
void BM_DoseSliceBrickUpdate(benchmark::State& state) {
  LoadedScene& scene = scene_for(RenderMode::isosurface);
  RenderVolume dose = *scene.render.dose;
  const int k = dose.geometry().dims.z / 2;
  std::vector<float> slice(size_t(dose.geometry().dims.x) * size_t(dose.geometry().dims.y));
  dose.read_slices(k, 1, slice.data());
  for (auto _ : state) {
    dose.write_slices(k, 1, slice.data());
    benchmark::DoNotOptimize(dose.bricks().lo.data());
  }
}
BENCHMARK(BM_DoseSliceBrickUpdate)->Unit(benchmark::kMicrosecond)->UseRealTime();

std::vector<float> random_floats(size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 4000.0f);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

void BM_MinMaxRun(benchmark::State& state) {
  const std::vector<float> v = random_floats(4096);
  const bool simd = state.range(0) != 0;
  for (auto _ : state) {
    float lo, hi;
    for (size_t i = 0; i + 9 <= v.size(); i += 9) {  // brick rows are 9 voxels long
      if (simd)
        minmax_run(v.data() + i, 9, &lo, &hi);
      else
        minmax_run_scalar(v.data() + i, 9, &lo, &hi);
      benchmark::DoNotOptimize(lo);
      benchmark::DoNotOptimize(hi);
    }
  }
  state.SetLabel(simd ? simd_target() : "scalar");
}
BENCHMARK(BM_MinMaxRun)->Arg(0)->Arg(1);

void BM_CornerRange(benchmark::State& state) {
  const std::vector<float> v = random_floats(8 * 512);
  const bool simd = state.range(0) != 0;
  for (auto _ : state) {
    for (size_t i = 0; i < v.size(); i += 8) {
      float lo, hi;
      if (simd)
        corner_range(v.data() + i, &lo, &hi);
      else
        corner_range_scalar(v.data() + i, &lo, &hi);
      benchmark::DoNotOptimize(lo);
      benchmark::DoNotOptimize(hi);
    }
  }
  state.SetLabel(simd ? simd_target() : "scalar");
}
BENCHMARK(BM_CornerRange)->Arg(0)->Arg(1);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::string scene;
  bench::load_bench_scene(RenderMode::mip, &scene);
  benchmark::AddCustomContext("scene", scene);
  benchmark::AddCustomContext("machine", bench::machine_description());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
