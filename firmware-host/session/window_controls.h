// The keyboard and mouse in the session window, as control commands: the same steering the
// joystick does, for people without one (docs/session.md lists the keys).
#pragma once

#include <array>

#include "drivers/display/window.h"
#include "firmware-host/session/interactive_session.h"

namespace vista {

struct KeyBinding {
  char key;
  ControlCommand command;
  const char* what;  // for the help line and the docs
};
// Letters: n/b next/previous beam, g/h gantry +/-5 deg, k/l collimator, w/s field +/-5 mm,
// u/d cut plane +/-5 mm, i/o dose isovalues up/down, m mode, c cut plane on/off, r reset.
const std::array<KeyBinding, 15>& key_bindings();

// Mouse drag orbits, the wheel zooms, keys as above: at most four commands per poll.
int window_commands(const WindowInput& in, std::array<ControlCommand, 4>& out);

}  // namespace vista
