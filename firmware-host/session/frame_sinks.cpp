// PNG sequence and Y4M sinks.
#include "firmware-host/session/frame_sinks.h"

#include <cstdio>

#include "core/error.h"
#include "io/png_file.h"

namespace vista {

PngSequenceSink::PngSequenceSink(std::filesystem::path folder) : folder_(std::move(folder)) {
  std::error_code ec;
  std::filesystem::create_directories(folder_, ec);
  if (ec || !std::filesystem::is_directory(folder_))
    throw InputError(folder_.string(), "cannot create the frame folder: " + ec.message());
}

std::filesystem::path PngSequenceSink::path_of(uint64_t index) const {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06llu.png", static_cast<unsigned long long>(index));
  return folder_ / name;
}

void PngSequenceSink::present(const RgbImage& image, uint64_t index) {
  write_png(path_of(index), image, PngCompression::fast);
}

Y4mSink::Y4mSink(const std::filesystem::path& path, int width, int height, int fps)
    : writer_(path, width, height, fps) {}

}  // namespace vista
