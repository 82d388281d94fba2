// The PLUS toolkit's SpinePhantomFreehand recording from the shared data, read once per test
// binary; tests skip when the shared data is absent.
#pragma once

#include <filesystem>
#include <optional>

#include "io/data_directory.h"
#include "io/plus_sequence.h"

namespace vista::test {

// A file in the shared data's us/ folder; empty when the shared data is absent.
inline std::filesystem::path shared_us_file(const char* name) {
  const auto data = find_data_directory(VISTA_SOURCE_DIR);
  return data ? *data / "us" / name : std::filesystem::path();
}

inline const PlusSequence* spine_phantom() {
  static std::optional<PlusSequence> s;
  static bool tried = false;
  if (!tried) {
    tried = true;
    const auto data = find_data_directory(VISTA_SOURCE_DIR);
    if (data && std::filesystem::exists(*data / "us/SpinePhantomFreehand.igs.mha")) {
      s = read_plus_sequence(*data / "us/SpinePhantomFreehand.igs.mha");
    }
  }
  return s ? &*s : nullptr;
}

}  // namespace vista::test

#define VISTA_REQUIRE_SPINE_PHANTOM() \
  if (!vista::test::spine_phantom())  \
  GTEST_SKIP() << "shared data not found (../shared/data or $VISTA_DATA_DIR)"
