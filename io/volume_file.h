// One volume from a single file, by its extension: MetaImage (.mha, .mhd) or NRRD (.nrrd, .nhdr).
#pragma once

#include <filesystem>

#include "core/scalar_volume.h"

namespace vista {

// InputError naming the file when the format is unknown or the file is bad.
ScalarVolume read_volume_file(const std::filesystem::path& path);

}  // namespace vista
