// Google Benchmark: dose engine updates on a 1-million-voxel grid (100^3 at 3 mm over a thorax-
// like phantom: water, lungs, a spine), three beams with every effect on; a single-beam edit;
// a weight change; and the cost of each effect, on 1 and 2 threads.
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench/thorax_phantom.h"

namespace {

using namespace vista;

// Registration shared by the per-thread-count cases.
void one_and_two_threads(benchmark::internal::Benchmark* b) {
  b->ArgNames({"threads"})
      ->Arg(1)
      ->Arg(2)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(1.0);
}

DoseEngineSettings settings(int threads, int effects) {
  DoseEngineSettings s;
  s.threads = threads;
  s.effects.heterogeneity = effects != 1;
  s.effects.scatter = effects != 2;
  return s;
}

// effects: 0 all, 1 heterogeneity off, 2 scatter off.
void BM_FullUpdate(benchmark::State& state) {
  DoseEngine e(machine(), thorax(), thorax().geometry,
               settings(int(state.range(0)), int(state.range(1))));
  std::vector<Beam> beams = three_beams();
  double turn = 0.0;
  for (auto _ : state) {
    turn += 1.0;  // every beam moves: all three recomputed
    for (Beam& b : beams) b.gantry_deg += 1.0;
    e.set_beams(beams);
    benchmark::DoNotOptimize(e.total().data());
  }
  state.counters["updates/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["voxels"] = double(thorax().geometry.voxel_count());
}
BENCHMARK(BM_FullUpdate)
    ->ArgNames({"threads", "effects"})
    ->ArgsProduct({{1, 2}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// Edits beam 1 of three once per iteration with `edit(beam, k)`: one beam recomputed.
template <typename Edit>
void beam_edits(benchmark::State& state, DoseEngine& e, Edit edit) {
  std::vector<Beam> beams = three_beams();
  e.set_beams(beams);
  int k = 0;
  for (auto _ : state) {
    edit(beams[1], ++k);
    e.edit_beam(1, beams[1]);
    benchmark::DoNotOptimize(e.total().data());
  }
  state.counters["updates/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  // The last computation's parts: depth tracing (0 when reused), lateral tables, voxel loop.
  state.counters["depth_ms"] = e.last_timings().depth_ms;
  state.counters["tables_ms"] = e.last_timings().tables_ms;
  state.counters["voxels_ms"] = e.last_timings().voxels_ms;
  state.counters["body_voxels"] = double(e.voxels_in_body());
}

// The gantry turns a degree: the depth table is traced again.
void gantry_edits(benchmark::State& state, DoseEngine& e) {
  beam_edits(state, e, [](Beam& b, int) { b.gantry_deg += 1.0; });
}

void BM_SingleBeamEdit(benchmark::State& state) {
  DoseEngine e(machine(), thorax(), thorax().geometry, settings(int(state.range(0)), 0));
  gantry_edits(state, e);
}
BENCHMARK(BM_SingleBeamEdit)->Apply(one_and_two_threads);

// A joystick changing a field size: one jaw moves inside the widest (so the depth table's
// width, set by the widest jaw, stays), the source does not: the table is reused and only the
// lateral tables and the voxel loop run.
void BM_ApertureEdit(benchmark::State& state) {
  DoseEngine e(machine(), thorax(), thorax().geometry, settings(int(state.range(0)), 0));
  beam_edits(state, e, [](Beam& b, int k) { b.x2_mm = 30.0 + double(k % 10); });
}
BENCHMARK(BM_ApertureEdit)->Apply(one_and_two_threads);

// The coarse-first pass of a gantry edit: twice the spacing (125 000 voxels), and twice the
// ray spacing and step of the depth table.
void BM_CoarseFirstEdit(benchmark::State& state) {
  DoseEngineSettings s = settings(int(state.range(0)), 0);
  s.bev_ray_spacing_mm *= 2;
  s.bev_step_mm *= 2;
  GridGeometry coarse = thorax().geometry;
  coarse.dims = glm::ivec3(50);
  coarse.spacing = glm::dvec3(6.0);
  DoseEngine e(machine(), thorax(), coarse, s);
  gantry_edits(state, e);
}
BENCHMARK(BM_CoarseFirstEdit)->Apply(one_and_two_threads);

void BM_WeightChange(benchmark::State& state) {
  DoseEngine e(machine(), thorax(), thorax().geometry, settings(2, 0));
  e.set_beams(three_beams());
  double mu = 100;
  for (auto _ : state) {
    e.set_weight(0, mu += 1);
    benchmark::DoNotOptimize(e.total().data());
  }
  state.counters["updates/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WeightChange)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
