// For window tests: an Xvfb server started when no display is set, and what the X server
// holds for a window (by title), read back with XGetImage. X11's headers stay in the .cpp: their
// macros (None, Status, Bool) clash with GoogleTest's and the project's names.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>

#include "core/image.h"

namespace vista::test {

// An Xvfb server of our own for the test's life, unless a display is already there.
class VirtualDisplay {
 public:
  VirtualDisplay();
  ~VirtualDisplay();
  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }

 private:
  pid_t pid_ = -1;
  bool ok_ = false;
  std::string why_;
};

// A connection to the display for reading windows back.
class ScreenReader {
 public:
  ScreenReader();  // the DISPLAY of the environment
  ~ScreenReader();
  bool ok() const { return display_ != nullptr; }
  // The window titled `title` as the server holds it (synchronised first); empty if absent.
  RgbImage window_image(const std::string& title, int width, int height);

 private:
  void* display_ = nullptr;
};

}  // namespace vista::test
