// Reads a scene file (TOML, see docs/scene-format.md) into a SceneDescription.
#pragma once

#include <filesystem>
#include <string_view>

#include "io/scene_description.h"

namespace vista {

// Throws InputError whose where() is "file:line:column" and whose message names the field.
// Unknown keys are errors too, so a misspelt setting is never silently ignored. Relative
// paths in the file are resolved against the file's directory.
SceneDescription read_scene_file(const std::filesystem::path& path);
SceneDescription parse_scene(std::string_view text, const std::filesystem::path& path);

}  // namespace vista
