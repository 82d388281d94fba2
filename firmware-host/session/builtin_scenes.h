// Scenes compiled into the program, so the demo runs with no files at all.
#pragma once

#include <string>

namespace vista {

// The TOML text of a built-in scene ("demo"), or nullptr when `name` is not one.
const char* builtin_scene(const char* name);
inline const char* builtin_scene(const std::string& name) {
  return builtin_scene(name.c_str());
}

}  // namespace vista
