// What the benchmarks share: the CThead scene (or the demo where the data is absent), timing
// by median, image errors against a supersampled reference, and small SVG plots.
#pragma once

#include <string>
#include <vector>

#include "firmware-host/session/scene_loader.h"
#include "render/frame_renderer.h"

namespace vista::bench {

// scenes/cthead.toml when ../shared/data holds CThead, else the built-in demo; `mode`
// replaces the scene's mode (DVR modes drop the cut plane, as a DVR study would).
LoadedScene load_bench_scene(RenderMode mode, std::string* name = nullptr);

// Median seconds of `frames` calls of f after one warm-up call.
template <class F>
double median_seconds(int frames, F&& f);

// A supersampled reference: `factor` x `factor` rays per pixel on the pixel's sub-grid,
// every pixel, box-averaged. Premultiplied colour over the background, 0..1.
ColorImage supersampled(const LoadedScene& scene, const Camera& camera, int factor,
                        FrameRenderer& renderer);

struct ImageError {
  double psnr_db = 0.0;         // over the 8-bit RGB image composited on the background
  double max_abs_levels = 0.0;  // largest single-channel error, 8-bit levels
};
ImageError image_error(const ColorImage& image, const ColorImage& reference,
                       const glm::vec3& background);

// Error against time: one line per series, log-scaled time axis. Writes an SVG file.
struct PlotSeries {
  std::string label;
  std::vector<double> ms, psnr;
  std::vector<std::string> point_labels;
};
void write_error_time_svg(const std::string& path, const std::string& title,
                          const std::vector<PlotSeries>& series);

// "2 x AMD EPYC ... (x86-64), SIMD AVX3": where numbers came from.
std::string machine_description();

}  // namespace vista::bench

#include "bench/bench_support_impl.h"
