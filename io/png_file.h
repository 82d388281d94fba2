// PNG files through libspng: writing rendered images and reading golden references.
#pragma once

#include <filesystem>

#include "core/image.h"

namespace vista {

// `small`: zlib's default level and every filter tried; `fast`: level 1 and the Sub filter,
// about 4x quicker to encode for files about a quarter larger (measured on session frames),
// for frame sequences written while a session runs.
enum class PngCompression { small, fast };

// Throws InputError naming the path on any failure, a full disk included.
void write_png(const std::filesystem::path& path, const RgbImage& image,
               PngCompression compression = PngCompression::small);
RgbImage read_png(const std::filesystem::path& path);

}  // namespace vista
