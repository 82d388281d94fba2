// The `vista` command line: render scenes to images and windows, answer point queries.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>

#include "core/error.h"
#include "drivers/display/image_window.h"
#include "firmware-host/bench_command.h"
#include "firmware-host/commission_command.h"
#include "firmware-host/devices_command.h"
#include "firmware-host/dose_command.h"
#include "firmware-host/info_command.h"
#include "firmware-host/interactive_viewer.h"
#include "firmware-host/plus_replay_command.h"
#include "firmware-host/progressive_command.h"
#include "firmware-host/recon_command.h"
#include "firmware-host/run_command.h"
#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/data_directory.h"
#include "io/png_file.h"
#include "io/scene_file.h"
#include "render/bitmap_font.h"
#include "render/legend.h"
#include "render/pick.h"
#include "render/progressive_refinement.h"
#include "render/test_modes.h"

namespace {

using namespace vista;

void report(const PointQuery& q, const std::string& unit, bool has_dose) {
  std::printf("point (%.1f, %.1f, %.1f) mm LPS: ", q.point.x, q.point.y, q.point.z);
  if (q.dose)
    std::printf("dose %s", format_dose(*q.dose, unit).c_str());
  else
    std::printf(has_dose ? "dose: outside the dose grid" : "no dose");
  if (q.anatomy) std::printf(", anatomy value %.0f", double(*q.anatomy));
  std::printf(", structures:");
  if (q.structures.empty()) std::printf(" none");
  for (const auto& s : q.structures) std::printf(" [%s]", s.c_str());
  std::printf("\n");
}

RgbImage side_by_side(const std::vector<RgbImage>& eyes) {
  RgbImage out(eyes[0].width * int(eyes.size()), eyes[0].height);
  for (size_t e = 0; e < eyes.size(); ++e)
    for (int y = 0; y < eyes[e].height; ++y)
      for (int x = 0; x < eyes[e].width; ++x) {
        const uint8_t* s = eyes[e].at(x, y);
        uint8_t* d = out.at(x + int(e) * eyes[0].width, y);
        d[0] = s[0];
        d[1] = s[1];
        d[2] = s[2];
      }
  return out;
}

// Sampling options shared by the subcommands that render.
struct SamplingOptions {
  int start = 1, final = 1;
  float threshold = 1.0f / 32.0f;
  std::string filter = "bilinear", scheme = "regions";

  void add_to(CLI::App* app) {
    app->add_option("--start-spacing", start,
                    "pixels between the first rays (1: one ray per pixel, no adaptive sampling)")
        ->check(CLI::IsMember({1, 2, 4, 8, 16, 32, 64}));
    app->add_option("--final-spacing", final, "pixels between rays where refinement stops")
        ->check(CLI::IsMember({1, 2, 4, 8, 16, 32, 64}));
    app->add_option("--threshold", threshold,
                    "colour difference (0..1) between neighbouring rays that refines");
    app->add_option("--filter", filter,
                    "resampling filter: box, bilinear, biquadratic, piecewise_quadratic, bicubic");
    app->add_option("--scheme", scheme, "work distribution: regions or scan_lines")
        ->check(CLI::IsMember({"regions", "scan_lines"}));
  }
  FrameSettings settings() const {
    FrameSettings s;
    s.sampling.start_spacing = std::max(start, final);
    s.sampling.final_spacing = final;
    s.sampling.threshold = threshold;
    s.filter = parse_resampling_filter(filter);
    s.scheme = scheme == "scan_lines" ? WorkScheme::scan_lines : WorkScheme::regions;
    return s;
  }
};

int run_render(const std::string& scene_name, const std::string& out_path, int width, int height,
               int threads, const FrameSettings& settings, const std::string& test_mode,
               bool window, double window_timeout, const std::vector<int>& pick, int upsample) {
  auto t0 = std::chrono::steady_clock::now();
  SceneDescription desc = load_scene_description(scene_name);
  if (desc.anatomy && upsample > 1) desc.anatomy->upsample = upsample;
  std::fprintf(stderr, "scene: %s (%s)\n", desc.title.c_str(), desc.file.c_str());
  LoadedScene scene =
      load_scene(desc, [](const std::string& m) { std::fprintf(stderr, "  %s\n", m.c_str()); });
  auto t1 = std::chrono::steady_clock::now();
  std::vector<Camera> cams = scene_cameras(scene, width, height);
  resolve_lights(scene, cams[0]);
  FrameRenderer renderer(threads);
  Frame frame;
  std::vector<RgbImage> images;
  for (const Camera& cam : cams)
    images.push_back(render_image(scene, renderer, cam, settings, frame));
  if (test_mode == "pattern")
    images.back() = sampling_pattern(frame, renderer.stats(), images.back());
  if (test_mode == "load") draw_load_graph(images.back(), renderer.stats());
  auto t2 = std::chrono::steady_clock::now();
  const std::string unit = scene.dose_unit.empty() ? "Gy" : scene.dose_unit;
  if (pick.size() == 2) {
    RayCaster caster;
    caster.begin_frame(scene.render, cams[0]);
    if (auto q = pick_pixel(caster, pick[0], pick[1])) {
      std::printf("pick pixel (%d, %d): ", pick[0], pick[1]);
      report(*q, unit, scene.render.dose != nullptr);
      const glm::vec3 mark(1.0f, 1.0f, 1.0f);
      for (int d = -6; d <= 6; ++d) {
        images[0].blend(pick[0] + d, pick[1], mark, 1.0f);
        images[0].blend(pick[0], pick[1] + d, mark, 1.0f);
      }
      if (q->dose)
        draw_text(images[0], pick[0] + 8, pick[1] + 4, format_dose(*q->dose, unit), mark, 2);
    } else {
      std::printf("pick pixel (%d, %d): the ray meets nothing opaque\n", pick[0], pick[1]);
    }
  }
  RgbImage img = images.size() == 1 ? images[0] : side_by_side(images);
  write_png(out_path, img);
  const double load_s = std::chrono::duration<double>(t1 - t0).count();
  const double render_s = std::chrono::duration<double>(t2 - t1).count();
  std::fprintf(stderr,
               "wrote %s (%dx%d%s); load %.2f s, render %.2f s on %d threads, %lld rays%s\n",
               out_path.c_str(), img.width, img.height,
               cams.size() > 1 ? ", stereo left|right" : "", load_s, render_s, renderer.threads(),
               static_cast<long long>(renderer.stats().rays), cams.size() > 1 ? " (last eye)" : "");
  if (window) {
    if (display_available())
      show_image(img, "Vista - " + desc.title, window_timeout);
    else
      std::fprintf(stderr, "no display: image written only (set DISPLAY to see a window)\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Vista: multimodal volume rendering for radiation treatment planning"};
  app.require_subcommand(1);

  auto* render = app.add_subcommand("render", "render a scene to a PNG (and a window)");
  std::string scene, out = "vista.png";
  int width = 640, height = 512, threads = 0;
  bool window = false;
  double window_timeout = 0.0;
  std::vector<int> pick;
  render->add_option("scene", scene, "scene file (TOML), or a built-in scene: demo")->required();
  render->add_option("-o,--output", out, "output PNG");
  render->add_option("--width", width, "image width in pixels")->check(CLI::Range(8, 8192));
  render->add_option("--height", height, "image height in pixels")->check(CLI::Range(8, 8192));
  render->add_option("--threads", threads, "render threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  render->add_flag("--window", window, "also show the image in a window when a display exists");
  render->add_option("--window-timeout", window_timeout, "close the window after this many s");
  render->add_option("--pick", pick, "report dose and tissue at pixel X Y")->expected(2);
  int upsample = 1;
  render->add_option("--upsample", upsample, "the anatomy N times finer per axis (trilinear)")
      ->check(CLI::Range(1, 4));
  SamplingOptions render_sampling;
  render_sampling.add_to(render);
  std::string test_mode;
  render
      ->add_option("--test-mode", test_mode,
                   "pattern: rays over the region assignments (Fig. 15); load: worker load bars "
                   "(Fig. 16)")
      ->check(CLI::IsMember({"pattern", "load"}));

  auto* view = app.add_subcommand("view", "a window on a scene: drag to rotate, wheel to zoom");
  std::string view_scene = "demo";
  ViewerOptions vo;
  double view_target_ms = 0.0;
  view->add_option("scene", view_scene, "scene file or built-in name (default: demo)");
  view->add_option("--width", vo.width, "window width")->check(CLI::Range(64, 8192));
  view->add_option("--height", vo.height, "window height")->check(CLI::Range(64, 8192));
  view->add_option("--threads", vo.threads, "render threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  view->add_option("--moving-spacing", vo.progressive.moving_spacing,
                   "pixels between rays while moving")
      ->check(CLI::IsMember({1, 2, 4, 8, 16}));
  view->add_option("--target-ms", view_target_ms, "adapt the moving spacing to this frame time");
  view->add_option("--cine-frames", vo.progressive.cine_frames, "frames of the rocking loop")
      ->check(CLI::Range(0, 64));
  view->add_option("--max-frames", vo.max_frames, "stop after this many frames (scripts, tests)");

  auto* prog = app.add_subcommand(
      "progressive", "headless adaptive-progressive session: orbit, then refine and rock");
  std::string prog_scene = "demo", prog_out;
  int moving = 10, still = 20;
  ProgressiveSettings ps;
  double target_ms = 0.0;
  prog->add_option("scene", prog_scene, "scene file or built-in name (default: demo)");
  prog->add_option("--moving", moving, "frames with the camera orbiting")
      ->check(CLI::Range(1, 10000));
  prog->add_option("--still", still, "frames held still afterwards")->check(CLI::Range(0, 10000));
  prog->add_option("--moving-spacing", ps.moving_spacing, "pixels between rays while moving")
      ->check(CLI::IsMember({1, 2, 4, 8, 16}));
  prog->add_option("--target-ms", target_ms, "adapt the moving spacing to this frame time");
  prog->add_option("--cine-frames", ps.cine_frames, "frames of the rocking loop")
      ->check(CLI::Range(0, 64));
  prog->add_option("--cine-degrees", ps.cine_amplitude_deg, "rocking amplitude");
  prog->add_option("--output-prefix", prog_out, "write the cine frames as PREFIXcineK.png");
  prog->add_option("--width", width, "image width")->check(CLI::Range(8, 8192));
  prog->add_option("--height", height, "image height")->check(CLI::Range(8, 8192));
  prog->add_option("--threads", threads, "render threads (0: all cores)")
      ->check(CLI::Range(0, 256));

  auto* probe = app.add_subcommand("probe", "dose, anatomy and structures at a patient point");
  std::string probe_scene;
  std::vector<double> point;
  probe->add_option("scene", probe_scene, "scene file or built-in name")->required();
  probe->add_option("--point", point, "x y z in mm (patient LPS)")->expected(3)->required();

  auto* bench = app.add_subcommand("bench", "time the ray casting of a scene's frames");
  std::string bench_scene = "demo";
  int frames = 10;
  bench->add_option("scene", bench_scene, "scene file or built-in name (default: demo)");
  bench->add_option("--frames", frames, "frames to render")->check(CLI::Range(1, 100000));
  bench->add_option("--width", width, "image width")->check(CLI::Range(8, 8192));
  bench->add_option("--height", height, "image height")->check(CLI::Range(8, 8192));
  bench->add_option("--threads", threads, "render threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  SamplingOptions bench_sampling;
  bench_sampling.add_to(bench);
  bool table = false;
  bench->add_flag("--table", table,
                  "every mode: coarse, refined and every-pixel frames on 1 thread and all");
  int orbit = 0;
  bench
      ->add_option("--orbit", orbit,
                   "every mode, every pixel, over N views orbiting the scene's target "
                   "(scenes/orbit.toml is the peers' scene)")
      ->check(CLI::Range(1, 3600));
  bool bench_stats = false;
  bench->add_flag("--stats", bench_stats,
                  "with --table or --orbit: what the rays cost (bricks, cells, cubics, hits)");
  std::vector<RenderMode> orbit_modes;
  bench->add_option("--upsample", upsample, "with --orbit: the anatomy N times finer per axis")
      ->check(CLI::Range(1, 4));
  bench->add_option("--mode", orbit_modes, "with --orbit: only these modes (repeatable)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, RenderMode>{{"isosurface", RenderMode::isosurface},
                                            {"dvr_shaded", RenderMode::dvr_shaded},
                                            {"mip", RenderMode::mip}}));
  bool features = false;
  bench->add_flag("--features", features,
                  "the scene with each feature (dose, cut plane, structures, beams) switched off "
                  "in turn: walks and frame times");
  bool orbit_general = false;
  bench->add_flag("--general", orbit_general,
                  "with --orbit: every ray takes the general walk (no per-scene variants)");

  auto* info = app.add_subcommand(
      "info", "what a DICOM directory or file, MetaImage (.mha/.mhd) or NRRD holds");
  std::string info_path;
  info->add_option("path", info_path, "directory or file")->required();

  auto* commission = app.add_subcommand(
      "commission", "fit the photon beam model to measured water data; write the machine file");
  std::string commission_data = "@data/dose", commission_out;
  commission->add_option("--data", commission_data,
                         "directory of the measured CSV files (default: the shared data's dose/)");
  commission->add_option("-o,--output", commission_out, "machine file to write (TOML)");

  auto* dose = app.add_subcommand(
      "dose", "the dose of a DICOM RT Plan on a DICOM CT (or of a scene's beams), to a MetaImage");
  DoseCommand dc;
  dose->add_option("--ct", dc.ct, "DICOM CT series directory");
  dose->add_option("--plan", dc.plan, "RT Plan file");
  dose->add_option("--scene", dc.scene, "a scene file (its anatomy and beams) instead");
  dose->add_option("--machine", dc.machines,
                   "machine file, one per energy, repeatable (default: the commissioned 6 MV)");
  dose->add_option("--spacing", dc.spacing_mm, "dose grid spacing, mm")
      ->check(CLI::Range(0.5, 20.0));
  dose->add_option("-o,--output", dc.output, "output MetaImage (.mha), Gy");
  dose->add_option("--threads", dc.threads, "threads (0: all cores)")->check(CLI::Range(0, 256));
  bool first_cp = false;
  dose->add_flag("--first-control-point", first_cp,
                 "each beam at its first control point only (fast look; not the delivered dose)");

  auto* recon = app.add_subcommand(
      "recon", "reconstruct a recorded tracked-ultrasound sweep (PLUS sequence) to a MetaImage");
  ReconCommand rc;
  double recon_spacing = 0.0;
  recon->add_option("sequence", rc.sequence, "PLUS sequence file (.igs.mha)")->required();
  recon
      ->add_option("--config", rc.config,
                   "PLUS device-set configuration: calibration and VolumeReconstruction")
      ->required();
  recon->add_option("--spacing", recon_spacing, "isotropic output spacing, mm (default: config)")
      ->check(CLI::Range(0.05, 20.0));
  recon->add_option("--method", rc.interpolation, "nearest or linear (default: config)")
      ->check(CLI::IsMember({"nearest", "linear"}));
  recon->add_option("--compounding", rc.compounding, "mean, maximum or latest (default: config)")
      ->check(CLI::IsMember({"mean", "maximum", "latest"}));
  recon->add_option("--temporal-offset", rc.temporal_offset_ms,
                    "tracker time minus video time, ms: poses are interpolated at frame time "
                    "plus this");
  recon->add_flag("--estimate-lag", rc.estimate_lag,
                  "temporal calibration first: the lag between tracker and video from this sweep "
                  "of a flat target (probe moved up and down), then reconstruct with it");
  recon->add_option("--threads", rc.threads, "pasting threads")->check(CLI::Range(1, 64));
  recon
      ->add_option("--fill", rc.fill,
                   "hole filling: config (default), none, nearest, gaussian, "
                   "gaussian_accumulation, inverse_distance or stick")
      ->check(CLI::IsMember({"config", "none", "nearest", "gaussian", "gaussian_accumulation",
                             "inverse_distance", "stick"}));
  recon
      ->add_option("--fill-size", rc.fill_size,
                   "that kernel's cube edge in voxels (odd; stick: its length limit)")
      ->check(CLI::Range(1, 15));
  recon->add_flag("--float", rc.float_output, "write float voxels (default: 8-bit as PLUS)");
  recon->add_flag("--weights", rc.weights, "also write the weight volume (NAME_weights.mha)");
  recon->add_flag("--quiet", rc.quiet, "no progress line");
  recon->add_option("-o,--output", rc.output, "output MetaImage (.mha)");

  PlusReplayCommand pr;
  auto* replay = app.add_subcommand(
      "plus-replay", "play a recorded PLUS sweep to OpenIGTLink clients as a PlusServer would");
  replay->add_option("sequence", pr.sequence, "PLUS sequence file (.igs.mha)")->required();
  replay->add_option("--config", pr.config, "PLUS device-set configuration (the calibration)")
      ->required();
  replay->add_option("--listen", pr.listen, "HOST:PORT to serve (default 127.0.0.1:18944)");
  replay->add_flag("--transforms", pr.transforms,
                   "send the tools' TRANSFORMs beside each IMAGE instead of embedding "
                   "ImageToReference");
  replay->add_option("--probe-tool", pr.probe_tool, "probe transform (default ProbeToTracker)");
  replay->add_option("--reference-tool", pr.reference_tool,
                     "reference transform (default ReferenceToTracker)");
  replay->add_option("--speed", pr.speed, "times the recorded pace")
      ->check(CLI::Range(0.01, 100.0));
  replay->add_flag("--loop", pr.loop, "start the sweep again after its last frame");
  replay->add_flag("--once", pr.once, "exit once a client has had the whole sweep");
  replay->add_flag("--quiet", pr.quiet, "no connection log");

  auto* devices = app.add_subcommand(
      "devices", "the HID devices, USB HID interfaces and V4L2 capture nodes attached");

  auto* record = app.add_subcommand(
      "record",
      "record HID devices (hid-recorder format) and video with probe poses (PLUS sequence)");
  RecordOptions ro;
  bool record_libusb = false;
  record->add_option(
      "--hid", ro.hid_paths,
      "a HID device to record (/dev/hidrawN, or BUS-PORT:C.I with --libusb); repeatable");
  record->add_flag("--libusb", record_libusb,
                   "open the HID devices through libusb instead of hidraw");
  record->add_option("--video", ro.video, "a V4L2 capture node (/dev/videoN)");
  record->add_option(
      "--probe-tracker", ro.probe_tracker,
      "one of the --hid devices: a pose tracker whose sensor gives each frame's ProbeToTracker");
  record->add_option("--probe-sensor", ro.probe_sensor, "the probe's sensor number on that tracker")
      ->check(CLI::Range(0, 7));
  record->add_option("--seconds", ro.seconds, "how long")->check(CLI::Range(0.1, 3600.0));
  record->add_option("-o,--output", ro.output, "directory for devices.hid and video.igs.mha")
      ->required();

  auto* run = app.add_subcommand(
      "run",
      "an interactive session: joystick-steered beams, live dose, stereo and head-tracked "
      "views (with no scene: the built-in session, no hardware needed)");
  RunOptions run_o;
  run->add_option("scene", run_o.scene, "scene file with a [session] table (default: built-in)");
  run->add_option("--seconds", run_o.seconds, "how long (default: the scene's)")
      ->check(CLI::Range(0.0, 86400.0));
  run->add_option("--frames", run_o.frames, "stop after this many frames");
  run->add_flag("--headless", run_o.headless, "no window even when a display exists");
  run->add_option("--frames-dir", run_o.frames_dir,
                  "write every frame as PNG here (headless default: vista-run)");
  run->add_option("--video", run_o.video, "write the frames as a YUV4MPEG2 video (.y4m)");
  run->add_option("--stereo", run_o.stereo,
                  "mono, side_by_side, top_bottom, frame_sequential or anaglyph");
  run->add_option("--view", run_o.view, "orbit, screen (head-tracked) or hmd");
  run->add_option("--width", run_o.width, "output width")->check(CLI::Range(16, 8192));
  run->add_option("--height", run_o.height, "output height")->check(CLI::Range(16, 8192));
  run->add_option("--threads", run_o.threads, "render threads (0: one per core)");
  run->add_option("--fps", run_o.fps, "frame-rate cap (0: none)")->check(CLI::Range(0.0, 1000.0));
  run->add_flag("--quiet", run_o.quiet, "only the summary");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) return run_session(run_o);
    if (*devices) return run_devices(stdout);
    if (*recon) {
      if (recon_spacing > 0) rc.spacing_mm = recon_spacing;
      rc.sequence = resolve_data_argument(rc.sequence, "sequence");
      rc.config = resolve_data_argument(rc.config, "--config");
      return run_recon(rc);
    }
    if (*replay) {
      pr.sequence = resolve_data_argument(pr.sequence, "sequence");
      pr.config = resolve_data_argument(pr.config, "--config");
      return run_plus_replay(pr);
    }
    if (*record) {
      ro.backend = record_libusb ? hid::HidBackend::libusb : hid::HidBackend::hidraw;
      return run_record(ro);
    }
    if (*render)
      return run_render(scene, out, width, height, threads, render_sampling.settings(), test_mode,
                        window, window_timeout, pick, upsample);
    if (*view) {
      vo.progressive.target_frame_s = view_target_ms / 1000.0;
      SceneDescription desc = load_scene_description(view_scene);
      LoadedScene loaded = load_scene(desc);
      return run_viewer(loaded, vo);
    }
    if (*prog) {
      ps.target_frame_s = target_ms / 1000.0;
      return run_progressive(prog_scene, width, height, threads, ps, moving, still, prog_out);
    }
    if (*bench && orbit > 0)
      return run_bench_orbit(bench_scene, orbit, width, height, bench_stats, orbit_modes,
                             orbit_general, upsample);
    if (*bench && features) return run_bench_features(bench_scene, width, height, frames);
    if (*bench && table) return run_bench_table(bench_scene, width, height, frames, bench_stats);
    if (*bench)
      return run_bench(bench_scene, width, height, threads, frames, bench_sampling.settings());
    if (*info) return run_info(info_path, stdout);
    if (*dose) {
      dc.every_control_point = !first_cp;
      return run_dose(dc);
    }
    if (*commission) {
      return run_commission(resolve_data_argument(commission_data, "--data"), commission_out);
    }
    if (*probe) {
      SceneDescription desc = load_scene_description(probe_scene);
      LoadedScene s = load_scene(desc);
      report(query_point(s.render, {point[0], point[1], point[2]}),
             s.dose_unit.empty() ? "Gy" : s.dose_unit, s.render.dose != nullptr);
      return 0;
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
