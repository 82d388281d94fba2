// `vista devices` and `vista record`: what hardware is attached, and recording it.
#pragma once

#include <cstdio>

#include "firmware-host/session/recorder.h"

namespace vista {

// Lists HID devices (hidraw and libusb) with what they are, and V4L2 capture nodes.
int run_devices(std::FILE* out);

// Records and prints what was written.
int run_record(const RecordOptions& options);

}  // namespace vista
