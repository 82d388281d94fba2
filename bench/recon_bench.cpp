// Freehand reconstruction speed: 820 x 616 frames (the SpinePhantomFreehand size, 0.08 mm
// pixels) pasted into a 0.5 mm grid, nearest and trilinear, one and two threads. The sweep
// moves 0.25 mm per frame and rocks, with the frames at 60 degrees to the grid's z slabs so
// both threads' slabs are crossed. Target (issue 8): >= 60 frames/s, nearest, one core. And
// the PlusServer source's ingest of such frames over loopback (Vista's replay as the sender).
#include <benchmark/benchmark.h>

#include <glm/gtc/matrix_transform.hpp>
#include <vector>

#include "firmware-host/recon/plus_replay_server.h"
#include "firmware-host/recon/plus_server_client.h"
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

// Frames of 820 x 616 from a replay (as fast as it can send, MF or mirrored UN storage) through
// the client's reassembly, CRC check and copy into its slots, to a consumer that takes and
// releases each one: what a PlusServer link can carry, not what a scanner sends (about 30 /s).
void BM_PlusServerIngest(benchmark::State& state) {
  UltrasoundSetup setup;
  auto seq = std::make_shared<PlusSequence>();
  seq->width = kWidth;
  seq->height = kHeight;
  seq->image_orientation = state.range(0) ? "UN" : "MF";
  const int frames = 16;
  for (int k = 0; k < frames; ++k) {
    seq->pixels.insert(seq->pixels.end(), sweep().pixels.begin(), sweep().pixels.end());
    PlusFrame f;
    f.timestamp_s = 0.04 * k;
    f.transforms["ProbeToTracker"] = {sweep().poses[size_t(k)], true};
    f.transforms["ReferenceToTracker"] = {glm::dmat4(1.0), true};
    seq->frames.push_back(f);
  }
  setup.sequence = seq;
  setup.image_to_probe = glm::dmat4(1.0);
  PlusReplaySettings rs;
  rs.listen.port = 0;
  rs.speed = 1e4;
  rs.loop = true;
  PlusReplayServer server(setup, rs);
  PlusServerSettings cs;
  cs.server.port = server.port();
  PlusServerClient client(cs, nullptr, nullptr);
  server.start();
  client.start();
  UltrasoundFrame f;
  uint64_t bytes = 0;
  for (auto _ : state) {
    while (!client.next(&f)) {
    }
    bytes += f.pixels.size();
    client.release(f);
  }
  client.stop();
  server.stop();
  state.counters["frames/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["MB/s"] = benchmark::Counter(double(bytes) * 1e-6, benchmark::Counter::kIsRate);
  state.counters["skipped (slots full)"] = double(client.stats().dropped_full.load());
  state.SetLabel(std::string(state.range(0) ? "UN stored, mirrored by the sender" : "MF") +
                 ", 820x616 8-bit");
}
BENCHMARK(BM_PlusServerIngest)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("mirrored")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
