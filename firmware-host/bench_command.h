// `vista bench`: frame times of a scene, one configuration or the standard table.
#pragma once

#include <string>
#include <vector>

#include "render/frame_renderer.h"

namespace vista {

// Renders the scene repeatedly and prints the median frame time of one configuration.
int run_bench(const std::string& scene_name, int width, int height, int threads, int frames,
              const FrameSettings& settings);
// The standard table of every mode, frame kind and thread count, as Markdown; with `stats`,
// then what the rays of each frame cost (RayCounters), counted in untimed frames.
int run_bench_table(const std::string& scene_name, int width, int height, int frames,
                    bool stats = false);
// The scene as described, then with each feature it has switched off in turn (the dose grid,
// the cut plane, structures, beam outlines, all of them): which walk its rays take and its
// coarse moving, refined and every-pixel frame times, to show that what a scene does not ask
// for costs nothing.
int run_bench_features(const std::string& scene_name, int width, int height, int frames);
// Every-pixel frames of `views` views orbiting the scene's target in each mode (isosurface,
// shaded DVR when the scene has a transfer function, MIP), on 1 thread and on all: mean time
// per view; with `stats`, what the rays of a view cost on average. `modes` limits the modes (all
// when empty); `general`: every ray takes the general walk, as before the specialised ones;
// `upsample`: the anatomy that many times finer per axis (the cost-growth rows).
int run_bench_orbit(const std::string& scene_name, int views, int width, int height, bool stats,
                    const std::vector<RenderMode>& modes = {}, bool general = false,
                    int upsample = 1);

}  // namespace vista
