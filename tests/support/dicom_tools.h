// Independent readings of DICOM files by DCMTK's command-line tools, and temporary folders.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "io/data_directory.h"

namespace vista::test {

inline bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " > /dev/null 2>&1").c_str()) == 0;
}

inline std::string run_program(const std::string& command) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(command.c_str(), "r"), pclose);
  if (!p) return out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p.get())) > 0) out.append(buf.data(), n);
  return out;
}

// Every value of every occurrence of a tag, in file order, as dcmdump prints them
// (dcmdump +L +P gggg,eeee: long values in full, tag searched at any nesting depth).
inline std::vector<std::vector<double>> dcmdump_numbers(const std::filesystem::path& file,
                                                        const std::string& tag) {
  std::vector<std::vector<double>> out;
  std::istringstream lines(run_program("dcmdump +L +P " + tag + " '" + file.string() + "'"));
  std::string line;
  while (std::getline(lines, line)) {
    const auto a = line.find('['), b = line.find(']');
    if (a == std::string::npos || b == std::string::npos) continue;
    std::vector<double> v;
    std::istringstream vals(line.substr(a + 1, b - a - 1));
    std::string item;
    while (std::getline(vals, item, '\\')) v.push_back(std::strtod(item.c_str(), nullptr));
    out.push_back(v);
  }
  return out;
}

inline std::vector<std::string> dcmdump_strings(const std::filesystem::path& file,
                                                const std::string& tag) {
  std::vector<std::string> out;
  std::istringstream lines(run_program("dcmdump +L +P " + tag + " '" + file.string() + "'"));
  std::string line;
  while (std::getline(lines, line)) {
    const auto a = line.find('['), b = line.find(']');
    if (a != std::string::npos && b != std::string::npos)
      out.push_back(line.substr(a + 1, b - a - 1));
  }
  return out;
}

inline std::filesystem::path shared_data() {
  if (auto d = find_data_directory(VISTA_SOURCE_DIR)) return *d;
  return VISTA_DATA_DIR_DEFAULT;
}

// A fresh directory under the system's temporary folder, removed when the test ends.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("vista_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace vista::test
