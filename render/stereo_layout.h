// How one output image holds a stereo pair: side by side, top and bottom, alternate frames for
// shutter glasses, or a red/cyan anaglyph; eyes are rendered at their own size and composed.
#pragma once

#include <glm/glm.hpp>

#include "core/image.h"

namespace vista {

enum class StereoLayout { mono, side_by_side, top_bottom, frame_sequential, anaglyph };
const char* stereo_layout_name(StereoLayout l);

// Eyes rendered per output frame (frame-sequential: one, alternating).
int eyes_per_frame(StereoLayout l);
// Each eye's image size for an output of width x height (side by side halves the width, top
// and bottom the height: the display stretches them back, as 3D televisions do).
glm::ivec2 eye_image_size(StereoLayout l, int width, int height);

// Puts eye 0 (left) or 1 (right) into the output (which has the output size). Anaglyph: red
// from the left eye, green and blue from the right. Never allocates.
void compose_eye(StereoLayout l, int eye, const RgbImage& eye_image, RgbImage& out);

}  // namespace vista
