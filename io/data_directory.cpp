// Data directory lookup: environment first, then upwards from a starting directory.
#include "io/data_directory.h"

#include <cstdlib>
#include <system_error>

#include "core/error.h"

namespace vista {

std::optional<std::filesystem::path> find_data_directory(const std::filesystem::path& start) {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("VISTA_DATA_DIR"); env && *env) return fs::path(env);
  std::error_code ec;
  fs::path dir = fs::absolute(start, ec);
  if (ec) return std::nullopt;
  for (; !dir.empty(); dir = dir.parent_path()) {
    const fs::path candidate = dir / "shared" / "data";
    if (fs::is_directory(candidate, ec)) return candidate;
    if (dir == dir.parent_path()) break;
  }
  return std::nullopt;
}

std::string resolve_data_argument(const std::string& path, const std::string& option) {
  if (path.rfind("@data/", 0) != 0) return path;
  const auto root = find_data_directory(std::filesystem::current_path());
  if (!root) throw InputError(option, "the shared data directory was not found");
  return (*root / path.substr(6)).string();
}

}  // namespace vista
