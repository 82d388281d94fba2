// The machine file of a commissioned photon beam model (TOML): every parameter and its provenance.
#pragma once

#include <filesystem>

#include "core/photon_beam_parameters.h"

namespace vista {

// InputError names the file, line and key that is missing or wrong.
PhotonBeamParameters read_beam_model(const std::filesystem::path& path);
void write_beam_model(const std::filesystem::path& path, const PhotonBeamParameters& m);

}  // namespace vista
