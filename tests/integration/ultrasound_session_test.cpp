// A whole ultrasound session: a synthetic tracked sweep (written as a PLUS recording and
// configuration) named by a scene's [ultrasound], played as a V4L2 grabber and a tracker,
// reconstructed live and rendered as it grows, with allocation and mutex traps armed on the
// render and reconstruction threads once their start-up is over. They must take none. The same
// sweep from a PlusServer (Vista's replay of it) traps the network thread too.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <map>
#include <string>

#include "core/monotonic_clock.h"
#include "firmware-host/recon/plus_replay_server.h"
#include "firmware-host/session/interactive_session.h"
#include "firmware-host/session/session_devices.h"
#include "io/scene_file.h"
#include "tests/support/allocation_trap.h"
#include "tests/support/sweep_setup.h"

namespace vista {
namespace {

// `from_plus`: the recording is served by a PlusServer replay and the scene's source is plus.
void run_ultrasound_session(bool from_plus) {
  // A directory of this process's own: both tests of this file write the sweep, side by side
  // under ctest -j.
  const auto dir =
      std::filesystem::temp_directory_path() / ("vista_us_session_" + std::to_string(::getpid()));
  const auto [seq, xml] = test::write_sweep(test::make_sweep(0.0, true, 41, 0.04), dir, "sweep");
  const std::string text = R"(
title = "ultrasound session"
legend = false
[ultrasound]
source = "sequence"
path = ")" + seq.string() + R"("
config = ")" + xml.string() +
                           R"("
fill = "gaussian"
[[ultrasound.surface]]
value = 150
color = [1.0, 0.8, 0.5]
[cut_plane]
point = [17.0, 7.0, 10.0]
normal = [0.0, 1.0, 0.0]
opacity = 0.0
[camera]
eye = [17.0, -120.0, 80.0]
target = [17.0, 7.0, 10.0]
up = [0.0, 0.0, 1.0]
fov_deg = 30
)";
  const SceneDescription desc = parse_scene(text, "ultrasound_session.toml");
  LoadedScene scene = load_scene(desc, {}, false, false);
  ASSERT_TRUE(scene.ultrasound);
  EXPECT_EQ(scene.render.ultrasound, nullptr);  // a session reconstructs it live
  std::unique_ptr<PlusReplayServer> replay;
  if (from_plus) {
    PlusReplaySettings rs;
    rs.listen.port = 0;
    replay = std::make_unique<PlusReplayServer>(*scene.ultrasound, rs);
    // The frames come from the network now, on the sweep's grid.
    scene.ultrasound = std::make_shared<UltrasoundSetup>(
        test::as_plus_source(*scene.ultrasound, "127.0.0.1:" + std::to_string(replay->port())));
    replay->start();
  }

  SessionOptions o;
  o.view.width = 160;
  o.view.height = 120;
  o.controls = default_controls();
  o.moving.sampling.start_spacing = 4;
  o.moving.sampling.final_spacing = 2;
  o.still.sampling.start_spacing = 4;
  o.still.sampling.final_spacing = 1;
  o.quiet = true;
  o.stop_when_inputs_end = true;
  o.settle_s = 0.3;
  o.seconds = 30;  // a bound should the sweep never end
  std::map<std::string, test::ThreadTrapRecord> results;
  for (const char* t : {"render", "control", "reconstruction"}) results[t];
  if (from_plus) results["plus server"];
  o.realtime_hook = [&](const char* thread, bool steady) { results.at(thread).hook(steady); };

  std::vector<uint64_t> frames_shown;  // ultrasound frames in each picture, in order
  RgbImage early, last;
  InteractiveSession* running = nullptr;
  o.on_frame = [&](const SessionFrame& f, const RgbImage& img) {
    // A network source never ends by itself: stop once the whole sweep is shown.
    if (from_plus && f.ultrasound_frames >= 40 && running) running->stop();
    frames_shown.push_back(f.ultrasound_frames);
    if (f.ultrasound_frames > 0 && f.ultrasound_frames <= 10 && early.width == 0) early = img;
    last = img;
  };
  InteractiveSession session(scene, o,
                             session_devices(o.view, monotonic_ns(), scene.ultrasound.get()));
  running = &session;
  const SessionSummary sum = session.run();
  std::printf("%s", sum.ultrasound.c_str());
  EXPECT_NE(sum.ultrasound.find("40 pasted"), std::string::npos) << sum.ultrasound;
  // The replay does not send a frame whose ImageToReference is INVALID, as PlusServer does not.
  if (!from_plus) {
    EXPECT_NE(sum.ultrasound.find("1 next to an invalid pose"), std::string::npos);
  }
  EXPECT_NE(sum.ultrasound.find("(0 dropped waiting)"), std::string::npos);
  // Live: the pictures showed the volume at many stages of the sweep, never going back.
  ASSERT_FALSE(frames_shown.empty());
  EXPECT_EQ(frames_shown.back(), 40u);
  EXPECT_TRUE(std::is_sorted(frames_shown.begin(), frames_shown.end()));
  std::vector<uint64_t> stages(frames_shown);
  stages.erase(std::unique(stages.begin(), stages.end()), stages.end());
  EXPECT_GT(stages.size(), 8u);
  // The surface grew: the last picture differs from one early in the sweep.
  ASSERT_GT(early.width, 0);
  size_t changed = 0;
  for (size_t i = 0; i < last.rgb.size(); ++i) changed += last.rgb[i] != early.rgb[i];
  EXPECT_GT(changed, 1000u);
  for (const auto& [name, r] : results) {
    ASSERT_TRUE(r.armed && r.disarmed) << name;
    EXPECT_EQ(r.allocations, 0) << name;
    EXPECT_EQ(r.locks, 0) << name;
  }
}

TEST(UltrasoundSession, SweepReconstructsLiveWithoutAllocatingOrLocking) {
  run_ultrasound_session(false);
}

TEST(UltrasoundSession, SweepFromAPlusServerReconstructsLiveWithoutAllocatingOrLocking) {
  run_ultrasound_session(true);
}

}  // namespace
}  // namespace vista
