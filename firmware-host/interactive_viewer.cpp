// The viewer loop: input -> camera -> ProgressiveRefinement -> render or replay -> window.
#include "firmware-host/interactive_viewer.h"

#include <SDL.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "drivers/display/window.h"
#include "render/bitmap_font.h"
#include "render/test_modes.h"

namespace vista {

int run_viewer(LoadedScene& scene, const ViewerOptions& o) {
  Camera view = scene_cameras(scene, o.width, o.height)[0];
  const glm::dvec3 pivot = point_on_view_axis(view, glm::dvec3(0.0));
  ProgressiveSettings ps = o.progressive;
  ProgressiveRefinement progressive(ps, pivot);
  FrameRenderer renderer(o.threads);
  Frame frame;
  std::vector<RgbImage> cine(size_t(std::max(ps.cine_frames, 1)));
  Window window("Vista - " + scene.description.title +
                    "  (drag: rotate, wheel: zoom, f: filter, p/l: test modes, q: quit)",
                o.width, o.height);
  static const char* kPhase[] = {"moving", "refining", "building cine", "cine"};
  int test_mode = 0;  // 0 none, 1 sampling pattern (Fig. 15), 2 load bars (Fig. 16)
  bool first = true;
  int frames = 0, rendered = 0;
  double last_ms = 0.0;
  for (; o.max_frames <= 0 || frames < o.max_frames; ++frames) {
    const WindowInput in = window.poll();
    if (in.quit) break;
    bool changed = first;
    first = false;
    if (in.drag_x != 0.0 || in.drag_y != 0.0) {
      view = rotated_about(view, pivot, view.up, -0.01 * in.drag_x);
      view = rotated_about(view, pivot, view.right, -0.01 * in.drag_y);
      changed = true;
    }
    if (in.wheel != 0.0) {
      const double k = std::pow(0.9, in.wheel);  // towards the pivot, never through it
      view.eye = pivot + (view.eye - pivot) * k;
      changed = true;
    }
    if (in.key == 'f') {
      ps.frame.filter = ResamplingFilter((int(ps.frame.filter) + 1) % 5);
      progressive = ProgressiveRefinement(ps, pivot);
      changed = true;
    }
    if (in.key == 'p' || in.key == 'l') {
      test_mode = test_mode == (in.key == 'p' ? 1 : 2) ? 0 : (in.key == 'p' ? 1 : 2);
      changed = true;
    }
    resolve_lights(scene, view);
    const ProgressiveStep step = progressive.next(view, changed);
    if (step.action == ProgressiveStep::Action::play_cine) {
      window.present(cine[size_t(step.cine_frame)]);
      SDL_Delay(80);  // about 12 frames a second: a gentle rock
      continue;
    }
    if (step.action == ProgressiveStep::Action::hold) {
      SDL_Delay(16);
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    RgbImage img =
        render_image(scene, renderer, step.camera, step.settings, frame, step.refines_previous);
    last_ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progressive.frame_took(last_ms / 1e3);
    ++rendered;
    if (test_mode == 1) img = sampling_pattern(frame, renderer.stats(), img);
    if (test_mode == 2) draw_load_graph(img, renderer.stats());
    char status[128];
    std::snprintf(status, sizeof status, "%s  %d px  %s  %.0f ms", kPhase[int(progressive.phase())],
                  step.settings.sampling.final_spacing,
                  resampling_filter_name(step.settings.filter), last_ms);
    draw_text(img, o.width - text_width(status) - 6, o.height - 12, status, glm::vec3(0.8f));
    if (step.action == ProgressiveStep::Action::render_cine) cine[size_t(step.cine_frame)] = img;
    window.present(img);
  }
  std::fprintf(stderr, "view: %d frames shown, %d rendered, last %.1f ms, phase %s\n", frames,
               rendered, last_ms, kPhase[int(progressive.phase())]);
  return 0;
}

}  // namespace vista
