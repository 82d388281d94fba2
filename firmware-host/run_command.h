// `vista run`: an interactive session on a scene (by default the built-in one that needs no
// hardware), in a window when there is a display, else headless to files.
#pragma once

#include <cstdint>
#include <string>

namespace vista {

struct RunOptions {
  std::string scene;         // empty: the built-in "session"
  double seconds = -1;       // < 0: the scene's [session] seconds
  uint64_t frames = 0;       // > 0: stop after this many frames
  bool headless = false;     // no window even when a display exists
  std::string frames_dir;    // PNG sequence (headless default: vista-run/)
  std::string video;         // YUV4MPEG2 file
  std::string stereo, view;  // override the scene's
  int width = 0, height = 0;
  int threads = 0;
  double fps = 0;  // frame-rate cap (0: none)
  bool quiet = false;
};

int run_session(const RunOptions& options);

}  // namespace vista
