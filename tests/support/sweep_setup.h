// A synthetic sweep as the live stage takes it: written as a PLUS recording and configuration
// and resolved as a scene's [ultrasound] would be, and the same grid and calibration with the
// frames coming from a PlusServer instead.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "firmware-host/recon/ultrasound_setup.h"
#include "tests/support/synthetic_sweep.h"

namespace vista::test {

// Holes between the frames filled by a Gaussian as they arrive; 60 generations a second. The
// files go to a directory of this process's own: tests that share a `dir` run side by side
// under ctest -j, and one truncating the other's files failed CI once.
inline UltrasoundSetup sweep_setup(const Sweep& w, const std::string& dir,
                                   const std::string& name) {
  const auto [seq_path, xml_path] = write_sweep(
      w, std::filesystem::temp_directory_path() / (dir + "_" + std::to_string(::getpid())), name);
  UltrasoundDescription d;
  d.path = seq_path.string();
  d.config = xml_path.string();
  d.fill = "gaussian";
  d.publish_hz = 60;
  return prepare_ultrasound(d);
}

// A PlusServer sends MF frames: no recording, no stored orientation to undo.
inline UltrasoundSetup as_plus_source(UltrasoundSetup s, std::string server = "") {
  s.sequence = nullptr;
  s.description.source = UltrasoundDescription::Source::plus;
  s.description.server = std::move(server);
  return s;
}

}  // namespace vista::test
