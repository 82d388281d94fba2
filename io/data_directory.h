// Finds the shared data directory (real CT, DICOM-RT, ultrasound) that lives outside the repo.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace vista {

// $VISTA_DATA_DIR when set; otherwise the first "shared/data" found beside `start` or one of
// its ancestors (the layout where the repository sits next to ../shared).
std::optional<std::filesystem::path> find_data_directory(const std::filesystem::path& start);

// A command-line path: "@data/..." inside the shared data directory (found from the working
// directory), anything else as given. InputError naming `option` when there is none.
std::string resolve_data_argument(const std::string& path, const std::string& option);

}  // namespace vista
