// `vista bench`: frame times of a scene, one configuration or the standard table.
#pragma once

#include <string>

#include "render/frame_renderer.h"

namespace vista {

// Renders the scene repeatedly and prints the median frame time of one configuration.
int run_bench(const std::string& scene_name, int width, int height, int threads, int frames,
              const FrameSettings& settings);
// The standard table of every mode, frame kind and thread count, as Markdown.
int run_bench_table(const std::string& scene_name, int width, int height, int frames);

}  // namespace vista
