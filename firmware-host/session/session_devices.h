// Opening the HID devices a scene's [session] names: scripts, recordings and simulated
// trackers through the mocks, real devices through hidraw or libusb.
#pragma once

#include <cstdint>

#include "firmware-host/session/interactive_session.h"
#include "io/scene_description.h"

namespace vista {

// Scripts and recordings are read now (InputError naming the scene's table); the openers
// start their clocks at start_ns (monotonic) and, for real devices, open on each call
// (InputError while the device is absent, which the reader retries).
SessionDevices session_devices(const SessionDescription& session, int64_t start_ns);

}  // namespace vista
