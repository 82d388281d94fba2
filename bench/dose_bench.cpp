// Google Benchmark: dose engine updates on a 1-million-voxel grid (100^3 at 3 mm over a thorax-
// like phantom: water, lungs, a spine), three beams with every effect on; a single-beam edit;
// a weight change; and the cost of each effect, on 1 and 2 threads.
#include <benchmark/benchmark.h>

#include <cmath>

#include "io/beam_model_file.h"
#include "sim/dose/dose_engine.h"
#include "sim/dose/photon_beam_model.h"

namespace {

using namespace vista;

const ScalarVolume& thorax() {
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

PhotonBeamParameters machine() {
  return read_beam_model(std::string(VISTA_SOURCE_DIR) + "/sim/dose/machines/elekta_6mv.toml");
}

std::vector<Beam> three_beams() {
  std::vector<Beam> b(3, square_field(80));
  b[0].gantry_deg = 0, b[1].gantry_deg = 120, b[2].gantry_deg = 240;
  for (Beam& x : b) x.weight = 100;
  return b;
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

void BM_SingleBeamEdit(benchmark::State& state) {
  DoseEngine e(machine(), thorax(), thorax().geometry, settings(int(state.range(0)), 0));
  std::vector<Beam> beams = three_beams();
  e.set_beams(beams);
  for (auto _ : state) {
    beams[1].gantry_deg += 1.0;
    e.edit_beam(1, beams[1]);
    benchmark::DoNotOptimize(e.total().data());
  }
  state.counters["updates/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SingleBeamEdit)
    ->ArgNames({"threads"})
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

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
