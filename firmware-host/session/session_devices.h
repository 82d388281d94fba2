// Opening the HID devices a scene's [session] names: scripts, recordings and simulated
// trackers through the mocks, real devices through hidraw or libusb.
#pragma once

#include <cstdint>

#include "firmware-host/recon/ultrasound_setup.h"
#include "firmware-host/session/interactive_session.h"
#include "io/scene_description.h"

namespace vista {

// Scripts and recordings are read now (InputError naming the scene's table); the openers
// start their clocks at start_ns (monotonic) and, for real devices, open on each call
// (InputError while the device is absent, which the reader retries).
// With `ultrasound`, its recording plays as a V4L2 device with its probe and reference poses
// on the same clock, or its grabber and pose tracker are opened.
SessionDevices session_devices(const SessionDescription& session, int64_t start_ns,
                               const UltrasoundSetup* ultrasound = nullptr);

}  // namespace vista
