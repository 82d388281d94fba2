// CT numbers to electron density relative to water, for radiological depth.
#pragma once

#include <array>
#include <utility>

namespace vista {

// A typical CT calibration (piecewise linear in HU), not a particular scanner's: air 0 (the
// few thousandths of real air are dropped, so depth counts from the skin), lung -700 HU at
// 0.30, fat -100 HU at 0.93, water 0 HU at 1.00, soft tissue 40 HU at 1.04, dense bone
// 1200 HU at 1.69, and 3000 HU (metal-free maximum) at 2.50. Replace it with the scanner's
// own for clinical use.
inline constexpr std::array<std::pair<double, double>, 8> kHuToElectronDensity = {{
    {-1000.0, 0.0},
    {-950.0, 0.0},
    {-700.0, 0.30},
    {-100.0, 0.93},
    {0.0, 1.00},
    {40.0, 1.04},
    {1200.0, 1.69},
    {3000.0, 2.50},
}};

// Clamped at both ends; NaN gives 0 (a voxel nobody can vouch for contributes no depth).
double electron_density(double hu);

}  // namespace vista
