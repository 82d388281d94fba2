// Serves until SIGINT or SIGTERM (or, with --once, until a client has had the whole sweep).
#include "firmware-host/plus_replay_command.h"

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "firmware-host/recon/plus_replay_server.h"

namespace vista {
namespace {
volatile sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}
}  // namespace

int run_plus_replay(const PlusReplayCommand& c) {
  UltrasoundDescription d;
  d.path = c.sequence;
  d.config = c.config;
  d.probe_tool = c.probe_tool;
  d.reference_tool = c.reference_tool;
  d.where = c.sequence;
  const UltrasoundSetup setup = prepare_ultrasound(d);
  PlusReplaySettings s;
  s.listen = net::parse_endpoint(c.listen, "--listen");
  s.embedded_pose = !c.transforms;
  s.speed = c.speed;
  s.loop = c.loop;
  if (!c.quiet) s.log = stderr_log("plus-replay");
  PlusReplayServer server(setup, s);
  std::printf("plus-replay: %zu frames of %d x %d from %s on %s:%u as %s\n",
              setup.sequence->frames.size(), setup.sequence->width, setup.sequence->height,
              c.sequence.c_str(), s.listen.host.c_str(), unsigned(server.port()),
              c.transforms
                  ? ("IMAGE + TRANSFORM (" + c.probe_tool + ", " + c.reference_tool + ")").c_str()
                  : "IMAGE with ImageToReference embedded");
  std::fflush(stdout);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  server.start();
  while (!g_stop && !(c.once && server.sweep_done()))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  server.stop();
  std::printf("plus-replay: %llu frames sent to %llu client(s)\n",
              static_cast<unsigned long long>(server.frames_sent()),
              static_cast<unsigned long long>(server.clients()));
  return 0;
}

}  // namespace vista
