// Freehand reconstruction speed: 820 x 616 frames (the SpinePhantomFreehand size, 0.08 mm
// pixels) pasted into a 0.5 mm grid, nearest and trilinear, one and two threads. The sweep
// moves 0.25 mm per frame and rocks, with the frames at 60 degrees to the grid's z slabs so
// both threads' slabs are crossed. Target (issue 8): >= 60 frames/s, nearest, one core.
#include <benchmark/benchmark.h>

#include <glm/gtc/matrix_transform.hpp>
#include <vector>

#include "firmware-host/recon/sequence_reconstruction.h"
#include "recon/output_extent.h"

namespace {
using namespace vista;

constexpr int kWidth = 820, kHeight = 616, kPoses = 64;

struct Sweep {
  std::vector<uint8_t> pixels;
  std::vector<glm::dmat4> poses;
  recon::FrameMask mask{kWidth, kHeight};
  GridGeometry grid;
  Sweep() {
    pixels.resize(size_t(kWidth) * kHeight);
    for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = uint8_t((i * 2654435761u) >> 24);
    for (int k = 0; k < kPoses; ++k)
      poses.push_back(glm::translate(glm::dmat4(1.0), {0.0, 0.25 * k, 0.0}) *
                      glm::rotate(glm::dmat4(1.0), glm::radians(60.0 + 2.0 * std::sin(k * 0.3)),
                                  glm::dvec3(1, 0, 0)) *
                      glm::scale(glm::dmat4(1.0), glm::dvec3(0.08)));
    grid = recon::output_extent(poses, mask, glm::dvec3(0.5));
  }
};

const Sweep& sweep() {
  static const Sweep s;
  return s;
}

void BM_PasteFrame(benchmark::State& state) {
  const Sweep& s = sweep();
  const auto interpolation =
      state.range(0) ? recon::Interpolation::linear : recon::Interpolation::nearest;
  const int threads = int(state.range(1));
  recon::ReconstructionVolume volume(s.grid, interpolation, recon::Compounding::mean);
  size_t k = 0;
  uint64_t pixels = 0;
  for (auto _ : state) {
    pixels +=
        paste_frame(volume, s.pixels.data(), kWidth, s.mask, s.poses[k % kPoses], threads).inserted;
    ++k;
  }
  state.counters["frames/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["pixels/frame"] = double(pixels) / double(std::max<size_t>(k, 1));
  state.SetLabel(std::string(recon::interpolation_name(interpolation)) + ", " +
                 std::to_string(threads) + " thread" + (threads > 1 ? "s" : "") + ", grid " +
                 std::to_string(s.grid.dims.x) + "x" + std::to_string(s.grid.dims.y) + "x" +
                 std::to_string(s.grid.dims.z));
}
BENCHMARK(BM_PasteFrame)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"linear", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
