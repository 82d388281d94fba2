// Frame timing for `vista bench`: medians over frames, display-ready (lines included).
#include "firmware-host/bench_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "firmware-host/session/scene_loader.h"
#include "render/cell_masks.h"
#include "render/lines.h"
#include "render/ray_caster.h"

namespace vista {

int run_bench(const std::string& scene_name, int width, int height, int threads, int frames,
              const FrameSettings& settings) {
  SceneDescription desc = load_scene_description(scene_name);
  LoadedScene scene = load_scene(desc);
  std::vector<Camera> cams = scene_cameras(scene, width, height);
  resolve_lights(scene, cams[0]);
  FrameRenderer renderer(threads);
  Frame frame;
  std::vector<double> t;
  for (int f = 0; f < frames; ++f) {
    const auto a = std::chrono::steady_clock::now();
    renderer.render(scene.render, cams[0], settings, frame);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  const double median = t[t.size() / 2];
  std::printf(
      "%s: %dx%d, %d threads, %d frames: median %.1f ms/frame (min %.1f, max %.1f), "
      "%.2f Mrays/s (%lld rays/frame)\n",
      desc.title.c_str(), width, height, renderer.threads(), frames, 1e3 * median, 1e3 * t.front(),
      1e3 * t.back(), double(renderer.stats().rays) / median / 1e6,
      static_cast<long long>(renderer.stats().rays));
  return 0;
}

// The standard table: per mode, coarse interactive frames (camera moving, 16 -> 4), fully
// refined frames (16 -> 1) and every-pixel frames, on 1 thread and on all, display-ready
// (lines drawn, resolved to RGB).
namespace {

const char* mode_name(RenderMode mode) {
  static const char* kMode[] = {"isosurface", "dvr", "shaded DVR", "MIP"};
  return kMode[int(mode)];
}

void print_counters_header() {
  std::printf("| mode | frame |");
  RayCounters::for_each_field([](const char* name, auto) { std::printf(" %s |", name); });
  std::printf("\n|---|---|");
  RayCounters::for_each_field([](const char*, auto) { std::printf("---|"); });
  std::printf("\n");
}

// One row of counters, divided by `frames` (a mean per frame).
void print_counters_row(const char* mode, const char* frame, const RayCounters& c, int frames) {
  std::printf("| %s | %s |", mode, frame);
  RayCounters::for_each_field([&](const char*, int64_t RayCounters::*m) {
    std::printf(" %lld |", static_cast<long long>((c.*m + frames / 2) / frames));
  });
  std::printf("\n");
}

// The median time of display-ready frames (ray casting, lines, resolved to RGB) after one
// untimed frame (allocation); `moving`: the camera turns a little each frame, as when dragged.
double median_frame_ms(const LoadedScene& scene, const Camera& base, const FrameSettings& settings,
                       int threads, int frames, bool moving, int64_t* rays) {
  const glm::dvec3 pivot = point_on_view_axis(base, glm::dvec3(0.0));
  FrameRenderer renderer(threads);
  Frame frame;
  LineDepth line_depth;
  std::vector<double> t;
  for (int f = 0; f <= frames; ++f) {
    const Camera cam = moving ? rotated_about(base, pivot, base.up, 0.003 * f) : base;
    const auto a = std::chrono::steady_clock::now();
    renderer.render(scene.render, cam, settings, frame);
    draw_lines(scene.lines, cam, frame.lattice, frame.spacing, frame.image, line_depth,
               renderer.pool());
    renderer.resolve(frame, scene.render.background, frame.display);
    if (f > 0)
      t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  if (rays) *rays = renderer.stats().rays;
  return 1e3 * t[t.size() / 2];
}

}  // namespace

int run_bench_table(const std::string& scene_name, int width, int height, int frames, bool stats) {
  SceneDescription desc = load_scene_description(scene_name);
  std::printf("%s, %dx%d, median of %d frames (%s)\n\n", desc.title.c_str(), width, height, frames,
              "vista bench --table");
  const int all = int(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("| mode | frame | rays/frame | 1 thread (ms) | %d threads (ms) | speed-up |\n", all);
  std::printf("|---|---|---|---|---|---|\n");
  static const char* kKind[] = {"coarse (moving, 16 -> 4)", "refined (16 -> 1)", "every pixel",
                                "coarsest (moving, 16 only)"};
  struct CountedRow {
    RenderMode mode;
    int kind;
    RayCounters counters;
  };
  std::vector<CountedRow> counted;
  for (RenderMode mode : {RenderMode::isosurface, RenderMode::dvr_shaded, RenderMode::mip}) {
    SceneDescription d = desc;
    d.mode = mode;
    if (mode != RenderMode::isosurface) d.cut_plane.reset();
    if (mode == RenderMode::dvr_shaded && d.transfer_points.empty()) continue;
    LoadedScene scene = load_scene(d);
    const Camera base = scene_cameras(scene, width, height)[0];
    resolve_lights(scene, base);
    for (int kind = 0; kind < 4; ++kind) {
      FrameSettings settings = kind == 2 ? FrameSettings::every_pixel() : FrameSettings{};
      if (kind == 0) settings.sampling.final_spacing = 4;
      if (kind == 3) settings.sampling.final_spacing = 16;
      double ms[2];
      int64_t rays = 0;
      for (int k = 0; k < 2; ++k)
        ms[k] = median_frame_ms(scene, base, settings, k == 0 ? 1 : all, frames,
                                kind == 0 || kind == 3, &rays);
      std::printf("| %s | %s | %lld | %.1f | %.1f | %.2f |\n", mode_name(mode), kKind[kind],
                  static_cast<long long>(rays), ms[0], ms[1], ms[0] / ms[1]);
      std::fflush(stdout);
      if (stats) {
        // The first frame of the same kind again, counted (a still view, or the first of a
        // moving sequence: the frames timed above cost the same work).
        FrameRenderer renderer(all);
        renderer.set_counting(true);
        Frame frame;
        renderer.render(scene.render, base, settings, frame);
        counted.push_back({mode, kind, renderer.stats().counters});
      }
    }
  }
  if (stats) {
    std::printf("\nWhat the rays of one frame cost (vista bench --stats):\n\n");
    print_counters_header();
    for (const CountedRow& r : counted)
      print_counters_row(mode_name(r.mode), kKind[r.kind], r.counters, 1);
  }
  return 0;
}

const char* walk_name(RayCaster::Variant v) {
  static const char* kWalk[] = {"general",     "anatomy isosurface", "anatomy DVR",
                                "anatomy MIP", "merged isosurface",  "merged DVR"};
  return kWalk[int(v)];
}

int run_bench_features(const std::string& scene_name, int width, int height, int frames) {
  const SceneDescription desc = load_scene_description(scene_name);
  const int all = int(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("%s, %dx%d, median of %d frames, each feature switched off in turn (%s)\n\n",
              desc.title.c_str(), width, height, frames, "vista bench --features");
  std::printf(
      "| scene | walk | coarse, moving (16 -> 4), %d threads (ms) | refined (16 -> 1), %d "
      "threads (ms) | every pixel, 1 thread (ms) |\n|---|---|---|---|---|\n",
      all, all);
  // What each row leaves out: the scene's description edited before loading, or what was
  // loaded (structures a phantom brings along; the beams' outlines, kept as their dose is).
  struct Row {
    const char* name;
    bool dose, cut_plane, structures, lines;
  };
  static const Row kRows[] = {
      {"as described", true, true, true, true},      {"no dose grid", false, true, true, true},
      {"no cut plane", true, false, true, true},     {"no structures", true, true, false, true},
      {"no beam outlines", true, true, true, false}, {"anatomy alone", false, false, false, false}};
  for (const Row& row : kRows) {
    SceneDescription d = desc;
    if (!row.dose) d.dose.reset();
    if (!row.cut_plane) d.cut_plane.reset();
    LoadedScene scene = load_scene(d);
    if (!row.structures)
      for (StructureStyle& st : scene.render.structures) st.visible = false;
    if (!row.lines) scene.lines.clear();
    const Camera base = scene_cameras(scene, width, height)[0];
    resolve_lights(scene, base);
    RayCaster caster;
    caster.begin_frame(scene.render, base);
    FrameSettings coarse;
    coarse.sampling.final_spacing = 4;
    const double moving = median_frame_ms(scene, base, coarse, all, frames, true, nullptr);
    const double refined =
        median_frame_ms(scene, base, FrameSettings{}, all, frames, false, nullptr);
    const double every =
        median_frame_ms(scene, base, FrameSettings::every_pixel(), 1, frames, false, nullptr);
    std::printf("| %s | %s | %.1f | %.1f | %.1f |\n", row.name, walk_name(caster.variant()), moving,
                refined, every);
    std::fflush(stdout);
  }
  return 0;
}

namespace {

struct EditTiming {
  const char* what;
  double frame_ms, masks_ms, after_ms, beyond_ms;
};

constexpr int kEditTries = 7;

double ms_since(std::chrono::steady_clock::time_point a) {
  return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

// An isosurface's value or the transfer function's values moved by one unit (and back, on
// alternate tries, so every try does the same work): the masks they outdate are rebuilt, as
// an editor must, before the frame that shows the edit, in place and on the renderer's
// workers, as an editor that keeps its masks would.
EditTiming time_edit(LoadedScene& scene, const Camera& cam, int threads) {
  RenderScene& rs = scene.render;
  const bool iso = rs.mode == RenderMode::isosurface;
  FrameRenderer renderer(threads);
  Frame frame;
  const FrameSettings settings = FrameSettings::every_pixel();
  resolve_lights(scene, cam);
  renderer.render(rs, cam, settings, frame);
  // Moves the values by `shift`, then rebuilds the masks they outdate: returns when the
  // rebuild began.
  auto edit = [&](float shift) {
    if (iso) {
      std::vector<float> values;
      for (IsoSurface& surface : rs.anatomy_surfaces) values.push_back(surface.value += shift);
      const auto a = std::chrono::steady_clock::now();
      if (!scene.anatomy_masks) scene.anatomy_masks = std::make_unique<CellMasks>();
      scene.anatomy_masks->rebuild(*rs.anatomy, values, &renderer.pool());
      rs.anatomy_masks = scene.anatomy_masks.get();
      return a;
    }
    std::vector<TransferPoint> points = rs.transfer_function.points();
    for (TransferPoint& p : points) p.value += shift;
    rs.transfer_function = TransferFunction(points, "bench edit");
    const auto a = std::chrono::steady_clock::now();
    if (!scene.anatomy_transfer_masks)
      scene.anatomy_transfer_masks = std::make_unique<TransferMasks>();
    scene.anatomy_transfer_masks->rebuild(*rs.anatomy, rs.transfer_function, &renderer.pool());
    rs.anatomy_transfer_masks = scene.anatomy_transfer_masks.get();
    return a;
  };
  // Each try times a frame, then the edit and the frame after it: the difference within a try
  // is what the edit adds, free of the drift between tries (a DVR frame varies by more than
  // the masks cost).
  std::vector<double> plain, masks, after, beyond;
  for (int k = 0; k < kEditTries; ++k) {
    auto a = std::chrono::steady_clock::now();
    renderer.render(rs, cam, settings, frame);
    plain.push_back(ms_since(a));
    a = edit(k % 2 == 0 ? 1.0f : -1.0f);
    masks.push_back(ms_since(a));
    renderer.render(rs, cam, settings, frame);
    after.push_back(ms_since(a));
    beyond.push_back(after.back() - plain.back());
  }
  if (kEditTries % 2 != 0) edit(-1.0f);  // back to the values as loaded, for what is timed after
  for (auto* v : {&plain, &masks, &after, &beyond}) std::sort(v->begin(), v->end());
  const size_t m = kEditTries / 2;
  return {iso ? "isovalue" : "transfer function", plain[m], masks[m], after[m], beyond[m]};
}

}  // namespace

int run_bench_orbit(const std::string& scene_name, int views, int width, int height, bool stats,
                    const std::vector<RenderMode>& modes, bool general, int upsample) {
  SceneDescription desc = load_scene_description(scene_name);
  if (desc.anatomy && upsample > 1) desc.anatomy->upsample = upsample;
  const int all = int(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("%s, %dx%d, every pixel, mean of %d orbit views (vista bench --orbit %d%s%s)\n\n",
              desc.title.c_str(), width, height, views, views, general ? " --general" : "",
              upsample > 1 ? (" --upsample " + std::to_string(upsample)).c_str() : "");
  std::printf("| mode | 1 thread (ms/view) | %d threads (ms/view) | speed-up | rays/view |\n", all);
  std::printf("|---|---|---|---|---|\n");
  std::vector<std::pair<RenderMode, RayCounters>> counted;
  std::vector<EditTiming> edits;
  for (RenderMode mode : {RenderMode::isosurface, RenderMode::dvr_shaded, RenderMode::mip}) {
    SceneDescription d = desc;
    d.mode = mode;
    if (mode == RenderMode::dvr_shaded && d.transfer_points.empty()) continue;
    if (!modes.empty() && std::find(modes.begin(), modes.end(), mode) == modes.end()) continue;
    LoadedScene scene = load_scene(d);
    const std::vector<Camera> cams = orbit_cameras(scene, views, width, height);
    const FrameSettings settings = FrameSettings::every_pixel();
    double ms[2];
    int64_t rays = 0;
    for (int k = 0; k < 2; ++k) {
      FrameRenderer renderer(k == 0 ? 1 : all);
      renderer.set_specialised(!general);
      Frame frame;
      renderer.render(scene.render, cams[0], settings, frame);  // allocation, warm caches
      double total = 0.0;
      rays = 0;
      for (const Camera& cam : cams) {
        resolve_lights(scene, cam);
        const auto a = std::chrono::steady_clock::now();
        renderer.render(scene.render, cam, settings, frame);
        total += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
        rays += renderer.stats().rays;
      }
      ms[k] = 1e3 * total / views;
    }
    std::printf("| %s | %.1f | %.1f | %.2f | %lld |\n", mode_name(mode), ms[0], ms[1],
                ms[0] / ms[1], static_cast<long long>(rays / views));
    std::fflush(stdout);
    if (mode != RenderMode::mip) edits.push_back(time_edit(scene, cams[0], all));
    if (stats) {
      FrameRenderer renderer(all);
      renderer.set_counting(true);
      renderer.set_specialised(!general);
      Frame frame;
      RayCounters sum;
      for (const Camera& cam : cams) {
        resolve_lights(scene, cam);
        renderer.render(scene.render, cam, settings, frame);
        sum.add(renderer.stats().counters);
      }
      counted.emplace_back(mode, sum);
    }
  }
  if (!edits.empty()) {
    std::printf(
        "\nThe first frame after an edit (view 0, %d threads, median of %d tries, each a frame, "
        "then the edit and the frame after it): the masks the edit outdates rebuilt, then the "
        "frame; beyond a frame is the median of each try's difference:\n\n",
        all, kEditTries);
    std::printf(
        "| edit | a frame (ms) | masks rebuilt (ms) | first frame after (ms) | beyond a frame "
        "(ms) |\n|---|---|---|---|---|\n");
    for (const EditTiming& e : edits)
      std::printf("| %s | %.1f | %.1f | %.1f | %.1f |\n", e.what, e.frame_ms, e.masks_ms,
                  e.after_ms, e.beyond_ms);
  }
  if (stats) {
    std::printf("\nWhat the rays of one view cost, mean of %d (vista bench --stats):\n\n", views);
    print_counters_header();
    for (const auto& [mode, c] : counted)
      print_counters_row(mode_name(mode), "every pixel", c, views);
  }
  return 0;
}

}  // namespace vista
