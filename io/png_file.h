// PNG files through libspng: writing rendered images and reading golden references.
#pragma once

#include <filesystem>

#include "render/image.h"

namespace vista {

// Throws InputError naming the path on any failure.
void write_png(const std::filesystem::path& path, const RgbImage& image);
RgbImage read_png(const std::filesystem::path& path);

}  // namespace vista
