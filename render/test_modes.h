// Test modes of VISTAnet section 4.4: the adaptive sampling pattern over the region
// assignments (Fig. 15) and a bar graph of each worker's load (Fig. 16).
#pragma once

#include "core/image.h"
#include "render/frame_renderer.h"

namespace vista {

// Each region tinted by the worker that rendered it (scan lines: one grey), with every ray
// the frame cast drawn as a white dot, over a faint copy of the image.
RgbImage sampling_pattern(const Frame& frame, const FrameStats& stats, const RgbImage& image);

// Bars of each worker's casting time normalised to the busiest, drawn into the image's
// lower-left corner with the percentages.
void draw_load_graph(RgbImage& image, const FrameStats& stats);

}  // namespace vista
