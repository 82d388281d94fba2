// The interactive session's frame rate and latencies, per view and stereo layout, on the
// built-in session (engine on loopback, scripted joystick, simulated head tracker), frames to
// memory only. The peer: a bare FrameRenderer rendering the same eye size and settings in the
// same process, so "pipeline / bare" says what the session's threads and compositing cost.
#include <chrono>
#include <cstdio>
#include <string>

#include "core/monotonic_clock.h"
#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/session/interactive_session.h"
#include "firmware-host/session/session_devices.h"
#include "firmware-host/session/streamed_dose.h"
#include "render/stereo_layout.h"

namespace {
using namespace vista;

double bare_render_ms(LoadedScene& scene, const FrameSettings& settings, int w, int h, int frames) {
  FrameRenderer renderer;
  Frame frame;
  Camera cam = scene_cameras(scene, w, h)[0];
  resolve_lights(scene, cam);
  std::vector<double> ms;
  for (int i = 0; i < frames + 2; ++i) {
    cam = rotated_about(cam, scene.description.camera.target, {0, 0, 1}, 0.01);  // moving
    const auto t0 = std::chrono::steady_clock::now();
    render_image(scene, renderer, cam, settings, frame);
    if (i >= 2)
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return percentiles(ms).p50;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 8.0;
  const SceneDescription desc = load_scene_description("session");
  LoadedScene scene = load_scene(desc, {}, false);
  LoadedScene peer = load_scene(desc, {}, true);  // the same dose, fetched once, for the peer
  std::vector<Beam> beams;
  for (const auto& b : scene_beams(scene)) beams.push_back(b.beam);
  struct Config {
    const char* name;
    SessionDescription::View view;
    SessionDescription::Stereo stereo;
    int width, height;
  };
  const Config configs[] = {
      {"orbit, mono (no head tracker)", SessionDescription::View::orbit,
       SessionDescription::Stereo::mono, 480, 480},
      {"screen, side by side", SessionDescription::View::screen,
       SessionDescription::Stereo::side_by_side, 960, 480},
      {"screen, anaglyph", SessionDescription::View::screen, SessionDescription::Stereo::anaglyph,
       480, 480},
      {"screen, frame-sequential", SessionDescription::View::screen,
       SessionDescription::Stereo::frame_sequential, 480, 480},
      {"hmd, side by side", SessionDescription::View::hmd, SessionDescription::Stereo::side_by_side,
       960, 480},
  };
  std::printf(
      "| session (%.0f s each) | frames/s | frame ms p50 / p90 | eye ms, bare renderer | "
      "pipeline / bare | head-to-photon ms p50 / p90 / p99 | joystick-to-photon ms p50 / "
      "p90 | edit-to-dose ms p50 / p90 (n) |\n",
      seconds);
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Config& c : configs) {
    SessionOptions o;
    o.view = *desc.session;
    o.view.view = c.view;
    o.view.stereo = c.stereo;
    o.view.width = c.width;
    o.view.height = c.height;
    o.controls = desc.controls;
    o.quiet = true;
    o.seconds = seconds;
    o.moving.sampling.start_spacing = 8;
    o.moving.sampling.final_spacing = 2;
    o.still.sampling.start_spacing = 8;
    o.still.sampling.final_spacing = 1;
    auto engine = start_dose_engine(*desc.dose, scene.anatomy.get(), desc.anatomy->hu_offset, beams,
                                    [](const std::string&) {});
    o.dose_engine = net::Endpoint{"127.0.0.1", engine->port()};
    o.dose_voxel = *igtl::parse_voxel(desc.dose->voxel);
    o.dose_relative = desc.dose->relative_to_max;
    InteractiveSession session(scene, o, session_devices(o.view, monotonic_ns()));
    const SessionSummary s = session.run();
    engine->stop();
    const glm::ivec2 eye = eye_image_size(StereoLayout(int(c.stereo)), c.width, c.height);
    const int eyes = eyes_per_frame(StereoLayout(int(c.stereo)));
    const double bare = bare_render_ms(peer, o.moving, eye.x, eye.y, 10);
    char head[64] = "no head tracker";
    if (s.head_to_photon_ms.count > 0)
      std::snprintf(head, sizeof head, "%.1f / %.1f / %.1f", s.head_to_photon_ms.p50,
                    s.head_to_photon_ms.p90, s.head_to_photon_ms.p99);
    std::printf(
        "| %s, %dx%d | %.1f | %.1f / %.1f | %.1f | %.2f | %s | %.1f / %.1f | %.0f / %.0f "
        "(%zu) |\n",
        c.name, c.width, c.height, double(s.frames) / s.seconds, s.frame_ms.p50, s.frame_ms.p90,
        bare, s.frame_ms.p50 / (bare * eyes), head, s.input_to_photon_ms.p50,
        s.input_to_photon_ms.p90, s.dose_latency_ms.p50, s.dose_latency_ms.p90,
        s.dose_latency_ms.count);
    std::fflush(stdout);
  }
  return 0;
}
