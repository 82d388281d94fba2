// Reads measured photon beam data (PDD, profiles, dosimetry factors) from the CSV files of
// ../shared/data/dose.
#pragma once

#include <filesystem>

#include "core/measured_beam_data.h"

namespace vista {

// Reads `elekta_6MV_ssd90_pdd.csv`, `elekta_6MV_ssd90_profiles.csv` and
// `elekta_6MV_dosimetry_factors.csv` from `directory`. '#' lines are comments. InputError
// names the file and line of anything malformed.
MeasuredBeamData read_measured_beam_data(const std::filesystem::path& directory);

}  // namespace vista
