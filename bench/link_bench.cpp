// The NIU link's voxel types measured: bytes per revision, loopback time from HELLO to a
// published revision, the renderer's decode time per revision, and the dose error against
// the engine's float dose, for the 1-million-voxel thorax and three beams. Prints Markdown.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "bench/thorax_phantom.h"
#include "firmware-host/dose_link/dose_link_client.h"
#include "firmware-host/dose_link/dose_server.h"
#include "io/niu/dose_slab.h"

namespace {

using namespace vista;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main() {
  DoseEngineSettings es;
  es.threads = 2;
  DoseEngine reference(machine(), thorax(), thorax().geometry, es);
  reference.set_beams(three_beams());
  const std::vector<float>& want = reference.total();
  const float top = *std::max_element(want.begin(), want.end());
  const GridGeometry& g = thorax().geometry;

  DoseServerSettings ss;
  ss.listen = {"127.0.0.1", 0};
  DoseServer server(std::make_unique<DoseEngine>(machine(), thorax(), g, es), three_beams(), ss);
  server.start();

  std::printf(
      "Dose link, 100 x 100 x 100 dose grid (one slice per IMAGE message), three beams, "
      "maximum %.3f Gy; median of 5 revisions over loopback TCP\n\n",
      double(top));
  std::printf(
      "| voxels | bytes per revision | wire time at 1 Gbit/s (ms) | loopback, HELLO to "
      "published (ms) | decode + bricks per revision (ms) | max error (Gy) | max error "
      "(%% of max) | mean error where > 10 %% (Gy) |\n|---|---|---|---|---|---|---|---|\n");
  for (igtl::DoseVoxel v : {igtl::DoseVoxel::u8, igtl::DoseVoxel::u16, igtl::DoseVoxel::f32}) {
    std::vector<double> loopback;
    uint64_t bytes = 0;
    std::vector<float> got;
    for (int run = 0; run < 5; ++run) {
      DoseLinkSettings ls;
      ls.engine = {"127.0.0.1", server.port()};
      ls.voxel = v;
      DoseLinkClient client(ls);
      const auto t0 = Clock::now();
      client.start();
      if (!client.wait_for_revisions(1, 60000)) {
        std::fprintf(stderr, "link_bench: no revision arrived\n");
        return 1;
      }
      loopback.push_back(ms_since(t0));
      bytes = client.stats().bytes;
      const DoseRevision* r = client.latest();
      got = r->volume->linear();
    }
    // The renderer's share alone: decoding every slab of a revision and refreshing its bricks.
    const float scale = igtl::voxel_scale(v, top);
    std::vector<std::vector<uint8_t>> slabs(size_t(g.dims.z));
    for (int k = 0; k < g.dims.z; ++k) {
      slabs[size_t(k)].resize(igtl::dose_slab_content_size(g, 1, v));
      igtl::encode_dose_slab(g, want.data(), k, 1, v, scale, slabs[size_t(k)]);
    }
    RenderVolume back(g, std::vector<float>(want.size(), 0.0f));
    std::vector<float> staging(size_t(g.dims.x) * size_t(g.dims.y));
    std::vector<double> decode;
    for (int run = 0; run < 5; ++run) {
      const auto t0 = Clock::now();
      for (int k = 0; k < g.dims.z; ++k) {
        igtl::DoseSlab s;
        igtl::decode_dose_slab(slabs[size_t(k)], &s);
        s.image.subvolume_offset[2] = 0;
        s.image.size[2] = 1;
        igtl::copy_slab_voxels(s, scale, staging.data());
        back.write_slices(k, 1, staging.data());
      }
      decode.push_back(ms_since(t0));
    }
    double worst = 0, sum = 0;
    size_t counted = 0;
    for (size_t n = 0; n < want.size(); ++n) {
      const double e = std::abs(double(got[n]) - double(want[n]));
      worst = std::max(worst, e);
      if (want[n] > 0.1f * top) sum += e, ++counted;
    }
    std::printf("| %s | %llu | %.1f | %.1f | %.1f | %.2g | %.3g | %.2g |\n", igtl::voxel_name(v),
                static_cast<unsigned long long>(bytes), double(bytes) * 8.0 / 1e6, median(loopback),
                median(decode), worst, 100.0 * worst / double(top),
                counted ? sum / double(counted) : 0.0);
  }
  server.stop();
  return 0;
}
