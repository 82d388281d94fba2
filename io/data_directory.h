// Finds the shared data directory (real CT, DICOM-RT, ultrasound) that lives outside the repo.
#pragma once

#include <filesystem>
#include <optional>

namespace vista {

// $VISTA_DATA_DIR when set; otherwise the first "shared/data" found beside `start` or one of
// its ancestors (the layout where the repository sits next to ../shared).
std::optional<std::filesystem::path> find_data_directory(const std::filesystem::path& start);

}  // namespace vista
