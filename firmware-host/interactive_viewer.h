// `vista view`: a window on a scene, steered with the mouse, with adaptive-progressive
// refinement and the rocking cine loop.
#pragma once

#include "firmware-host/session/scene_loader.h"
#include "render/progressive_refinement.h"

namespace vista {

struct ViewerOptions {
  int width = 640, height = 512, threads = 0;
  ProgressiveSettings progressive;
  int max_frames = 0;  // > 0: stop after this many displayed frames (scripts, tests)
};

// Runs until the window is closed (or max_frames). Returns the process exit status.
int run_viewer(LoadedScene& scene, const ViewerOptions& options);

}  // namespace vista
