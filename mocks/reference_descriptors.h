// Report descriptors with the report layouts of the reference devices, for fakes, replays and
// the uhid devices of the kernel tier.
#pragma once

#include <cstdint>
#include <span>

namespace vista::mocks {

// Logitech Extreme 3D Pro (046D:C215): 7-byte reports with no ID: X and Y 10 bits, hat 4 bits,
// twist (Rz) 8 bits, buttons 1-8, throttle (Slider) 8 bits, buttons 9-12, 4 bits padding.
// Built from the stick's published report layout; a descriptor captured from a real unit
// with hid-recorder can replace it without code changes.
std::span<const uint8_t> extreme_3d_pro_descriptor();

// 3Dconnexion SpaceNavigator style (046D:C626): report 1 translation X, Y, Z and report 2
// rotation Rx, Ry, Rz, 16-bit relative values -350..350; report 3 two buttons.
std::span<const uint8_t> space_navigator_descriptor();

}  // namespace vista::mocks
