// `vista commission`: fits the photon beam model to measured water data, writes the machine file.
#pragma once

#include <string>

namespace vista {

// Prints the fit and its agreement with every measured curve; writes `output` when not empty.
int run_commission(const std::string& data_dir, const std::string& output);

}  // namespace vista
