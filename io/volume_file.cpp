// Dispatch of single-file volume formats by extension.
#include "io/volume_file.h"

#include "core/error.h"
#include "io/metaimage.h"
#include "io/nrrd.h"

namespace vista {

ScalarVolume read_volume_file(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".mha" || ext == ".mhd") return read_metaimage(path).volume;
  if (ext == ".nrrd" || ext == ".nhdr") return read_nrrd(path).volume;
  throw InputError(path.string(),
                   "unknown volume format '" + ext + "' (expected .mha, .mhd, .nrrd or .nhdr)");
}

}  // namespace vista
