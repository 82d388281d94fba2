// `vista plus-replay`: plays a recorded PLUS sweep to OpenIGTLink clients as a PlusServer
// would, so a scene with a plus source runs without one.
#pragma once

#include <string>

namespace vista {

struct PlusReplayCommand {
  std::string sequence, config;
  std::string listen = "127.0.0.1:18944";
  std::string probe_tool = "ProbeToTracker", reference_tool = "ReferenceToTracker";
  bool transforms = false;  // IMAGE plus tool TRANSFORMs instead of an embedded ImageToReference
  double speed = 1.0;
  bool loop = false;
  bool once = false;  // exit when one client has had the whole sweep
  bool quiet = false;
};

int run_plus_replay(const PlusReplayCommand& c);

}  // namespace vista
