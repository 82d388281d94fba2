// `vista run`: assembles the scene, the dose engine or link, the devices and the sinks, runs
// the session on this thread and prints its summary.
#include "firmware-host/run_command.h"

#include <cstdio>
#include <memory>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/display/image_window.h"
#include "drivers/display/window.h"
#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/session/frame_sinks.h"
#include "firmware-host/session/interactive_session.h"
#include "firmware-host/session/session_devices.h"
#include "firmware-host/session/streamed_dose.h"
#include "render/stereo_layout.h"

namespace vista {
namespace {

SessionDescription::Stereo parse_stereo(const std::string& s) {
  static const char* const names[] = {"mono", "side_by_side", "top_bottom", "frame_sequential",
                                      "anaglyph"};
  for (int i = 0; i < 5; ++i)
    if (s == names[i]) return SessionDescription::Stereo(i);
  throw InputError("--stereo",
                   "expected mono, side_by_side, top_bottom, frame_sequential or anaglyph");
}

SessionDescription::View parse_view(const std::string& s) {
  if (s == "orbit") return SessionDescription::View::orbit;
  if (s == "screen") return SessionDescription::View::screen;
  if (s == "hmd") return SessionDescription::View::hmd;
  throw InputError("--view", "expected orbit, screen or hmd");
}

}  // namespace

int run_session(const RunOptions& ro) {
  auto say = [&](const std::string& m) {
    if (!ro.quiet) std::fprintf(stderr, "%s\n", m.c_str());
  };
  SceneDescription desc = load_scene_description(ro.scene.empty() ? "session" : ro.scene);
  SessionDescription view = desc.session.value_or(SessionDescription{});
  if (!ro.stereo.empty()) view.stereo = parse_stereo(ro.stereo);
  if (!ro.view.empty()) view.view = parse_view(ro.view);
  if (view.view == SessionDescription::View::hmd)
    view.stereo = SessionDescription::Stereo::side_by_side;
  if (ro.width > 0) view.width = ro.width;
  if (ro.height > 0) view.height = ro.height;
  LoadedScene scene = load_scene(desc, say, false, false);

  SessionOptions o;
  o.view = view;
  o.controls = desc.controls;
  o.threads = ro.threads;
  o.max_fps = ro.fps;
  o.quiet = ro.quiet;
  // A scene's seconds bound a headless run; a window stays until it is closed unless asked.
  o.seconds = ro.seconds >= 0 ? ro.seconds : 0.0;
  o.max_frames = ro.frames;
  o.moving.sampling.start_spacing = 8;
  o.moving.sampling.final_spacing = 2;
  o.still.sampling.start_spacing = 8;
  o.still.sampling.final_spacing = 1;
  // Still: refined adaptively at once, then every pixel its own ray, 32 rows a frame (a DVR
  // band of the default session costs about as much as a moving frame).
  o.complete_rows = 32;

  std::unique_ptr<DoseServer> engine;
  if (desc.dose && (desc.dose->source == DoseDescription::Source::engine ||
                    desc.dose->source == DoseDescription::Source::link)) {
    std::vector<Beam> beams;
    for (const auto& b : scene_beams(scene)) beams.push_back(b.beam);
    if (desc.dose->source == DoseDescription::Source::engine) {
      engine = start_dose_engine(*desc.dose, scene.anatomy.get(),
                                 desc.anatomy ? desc.anatomy->hu_offset : 0.0, beams, say);
      o.dose_engine = net::Endpoint{"127.0.0.1", engine->port()};
    } else {
      o.dose_engine = net::parse_endpoint(desc.dose->address, desc.dose->where + ": address");
    }
    o.dose_voxel = *igtl::parse_voxel(desc.dose->voxel);
    o.dose_relative = desc.dose->relative_to_max;
  } else if (scene.dose && desc.dose && desc.dose->relative_to_max) {
    o.dose_relative = false;  // loaded doses come with their levels already scaled
  }

  std::unique_ptr<Window> window;
  if (!ro.headless && display_available()) {
    try {
      window = std::make_unique<Window>("Vista - " + desc.title, view.width, view.height);
      o.window = window.get();
    } catch (const std::exception& e) {
      say(std::string("no window (") + e.what() + "); running headless");
    }
  }
  if (!window && ro.seconds < 0) o.seconds = view.seconds;
  std::unique_ptr<PngSequenceSink> png;
  std::unique_ptr<Y4mSink> video;
  std::string frames_dir = ro.frames_dir;
  if (!window && frames_dir.empty() && ro.video.empty()) frames_dir = "vista-run";
  if (!frames_dir.empty()) {
    png = std::make_unique<PngSequenceSink>(frames_dir);
    o.sinks.push_back(png.get());
  }
  if (!ro.video.empty()) {
    video = std::make_unique<Y4mSink>(ro.video, view.width, view.height,
                                      ro.fps > 0 ? int(ro.fps + 0.5) : 10);
    o.sinks.push_back(video.get());
  }
  if (!window && o.seconds <= 0 && o.max_frames == 0) o.stop_when_inputs_end = true;
  using Source = InputDeviceDescription::Source;
  const bool recorded_sweep = scene.ultrasound && scene.ultrasound->sequence;
  if (o.stop_when_inputs_end && view.joystick.source == Source::none &&
      view.six_dof.source == Source::none && view.head_tracker.source == Source::none &&
      !recorded_sweep)
    throw InputError(desc.file.string(),
                     "a headless session with no input devices needs --seconds or --frames");
  InteractiveSession session(scene, o,
                             session_devices(view, monotonic_ns(), scene.ultrasound.get()));
  say(std::string("session: ") + (window ? "window" : "headless") + ", " +
      stereo_layout_name(StereoLayout(int(view.stereo))) + ", " +
      (view.view == SessionDescription::View::orbit    ? "orbit view"
       : view.view == SessionDescription::View::screen ? "head-tracked screen view"
                                                       : "HMD view") +
      (o.seconds > 0 ? ", " + std::to_string(int(o.seconds)) + " s" : std::string()) +
      (window ? " (drag: orbit, wheel: zoom, n/b beam, g/h gantry, w/s field, m mode, q quit; "
                "docs/session.md)"
              : ""));
  const SessionSummary sum = session.run();
  std::printf("%s", sum.text().c_str());
  if (png) std::printf("frames: %s/frame_*.png\n", frames_dir.c_str());
  if (video) std::printf("video: %s\n", ro.video.c_str());
  if (engine) engine->stop();
  return 0;
}

}  // namespace vista
