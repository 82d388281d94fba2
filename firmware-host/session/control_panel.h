// The on-screen control panel (Dear ImGui): shows and sets what the joystick steers: the beams,
// dose isovalues and contour levels, the cut plane, the rendering mode and the refinement
// trade-off, with the link and device states.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "firmware-host/session/interactive_session.h"

namespace vista {

struct PanelView {
  const SteeringState* steering = nullptr;
  const std::vector<std::string>* beam_names = nullptr;
  const SessionFrame* frame = nullptr;  // the frame on screen
  double fps = 0;
  int moving_spacing = 2;     // ray spacing while things move (1: full quality)
  std::string link, devices;  // one-line states
};

// ImGui calls for one frame (between NewFrame and Render). Edits go out through `send`, the
// spacing through `set_spacing`.
void draw_control_panel(const PanelView& v, const std::function<void(const ControlCommand&)>& send,
                        const std::function<void(int)>& set_spacing);

}  // namespace vista
