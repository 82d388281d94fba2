// Xvfb start-up and XGetImage read-back (see x11_display.h).
#include "tests/support/x11_display.h"

#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

namespace vista::test {
namespace {

::Window find_window(Display* d, ::Window w, const char* title) {
  char* name = nullptr;
  if (XFetchName(d, w, &name) && name) {
    const bool match = std::string(name) == title;
    XFree(name);
    if (match) return w;
  }
  ::Window root, parent, *children = nullptr;
  unsigned n = 0;
  ::Window found = 0;
  if (XQueryTree(d, w, &root, &parent, &children, &n)) {
    for (unsigned i = 0; i < n && !found; ++i) found = find_window(d, children[i], title);
    if (children) XFree(children);
  }
  return found;
}

RgbImage read_window(Display* d, ::Window w, int width, int height) {
  RgbImage out(width, height);
  XImage* img = XGetImage(d, w, 0, 0, unsigned(width), unsigned(height), AllPlanes, ZPixmap);
  if (!img) return {};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const unsigned long p = XGetPixel(img, x, y);
      uint8_t* o = out.at(x, y);
      o[0] = uint8_t((p & img->red_mask) >> __builtin_ctzl(img->red_mask));
      o[1] = uint8_t((p & img->green_mask) >> __builtin_ctzl(img->green_mask));
      o[2] = uint8_t((p & img->blue_mask) >> __builtin_ctzl(img->blue_mask));
    }
  XDestroyImage(img);
  return out;
}

}  // namespace

VirtualDisplay::VirtualDisplay() {
  if (std::getenv("DISPLAY")) {
    ok_ = true;
    return;
  }
  const char* xvfb = "/usr/bin/Xvfb";
  if (access(xvfb, X_OK) != 0) {
    why_ = "Xvfb is not installed (Debian's xvfb; scripts/setup.sh installs it)";
    return;
  }
  for (int n = 90 + int(getpid() % 50); n < 200 && !ok_; ++n) {
    const std::string display = ":" + std::to_string(n);
    if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n))) continue;
    pid_ = fork();
    if (pid_ == 0) {
      execl(xvfb, xvfb, display.c_str(), "-screen", "0", "640x480x24", "-nolisten", "tcp",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    bool died = false;
    for (int i = 0; i < 100 && !ok_ && !died; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(n))) ok_ = true;
      died = waitpid(pid_, nullptr, WNOHANG) == pid_;  // the display was taken after all
    }
    if (ok_) {
      setenv("DISPLAY", display.c_str(), 1);
    } else {
      if (!died) {
        kill(pid_, SIGTERM);
        waitpid(pid_, nullptr, 0);
      }
      pid_ = -1;
    }
  }
  if (!ok_) why_ = "Xvfb did not start";
}
VirtualDisplay::~VirtualDisplay() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    unsetenv("DISPLAY");
  }
}

ScreenReader::ScreenReader() : display_(XOpenDisplay(nullptr)) {}
ScreenReader::~ScreenReader() {
  if (display_) XCloseDisplay(static_cast<Display*>(display_));
}

RgbImage ScreenReader::window_image(const std::string& title, int width, int height) {
  Display* d = static_cast<Display*>(display_);
  if (!d) return {};
  XSync(d, False);
  const ::Window w = find_window(d, DefaultRootWindow(d), title.c_str());
  return w ? read_window(d, w, width, height) : RgbImage{};
}

}  // namespace vista::test
