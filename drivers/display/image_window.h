// Shows a finished image in an SDL2 window until the user closes it.
#pragma once

#include <string>

#include "core/image.h"

namespace vista {

// True when a display server is reachable (DISPLAY or WAYLAND_DISPLAY set and SDL's video
// subsystem starts).
bool display_available();

// Blocks until the window is closed, Escape or Q is pressed, or timeout_s elapses (<= 0:
// no timeout). Throws std::runtime_error with SDL's message if the window cannot be made.
void show_image(const RgbImage& image, const std::string& title, double timeout_s = 0.0);

}  // namespace vista
