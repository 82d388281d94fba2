// `vista progressive`: a headless adaptive-progressive session, frame by frame.
#pragma once

#include <string>

#include "render/progressive_refinement.h"

namespace vista {

// The camera orbits for `moving` frames, then holds still while the image refines and the
// cine loop is built and played. Prints what each frame did; writes the cine frames as
// OUT_PREFIXcineK.png when out_prefix is not empty.
int run_progressive(const std::string& scene_name, int width, int height, int threads,
                    const ProgressiveSettings& settings, int moving, int still,
                    const std::string& out_prefix);

}  // namespace vista
