// `vista info PATH`: what a DICOM directory, DICOM file, MetaImage or NRRD holds.
#pragma once

#include <cstdio>
#include <string>

namespace vista {

// Prints modality, dimensions, spacing, orientation; structures with volumes; beams with
// angles and field sizes; the dose maximum and where it lies. Returns the exit status;
// InputError propagates for unreadable input.
int run_info(const std::string& path, std::FILE* out);

}  // namespace vista
