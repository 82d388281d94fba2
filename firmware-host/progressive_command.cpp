// The headless progressive session behind `vista progressive`.
#include "firmware-host/progressive_command.h"

#include <chrono>
#include <cstdio>
#include <vector>

#include "firmware-host/session/scene_loader.h"
#include "io/png_file.h"

namespace vista {

int run_progressive(const std::string& scene_name, int width, int height, int threads,
                    const ProgressiveSettings& ps, int moving, int still,
                    const std::string& out_prefix) {
  SceneDescription desc = load_scene_description(scene_name);
  LoadedScene scene = load_scene(desc);
  const Camera base = scene_cameras(scene, width, height)[0];
  resolve_lights(scene, base);
  const glm::dvec3 pivot = point_on_view_axis(base, glm::dvec3(0.0));
  ProgressiveRefinement progressive(ps, pivot);
  FrameRenderer renderer(threads);
  Frame frame;
  std::vector<RgbImage> cine(size_t(std::max(ps.cine_frames, 1)));
  std::printf("frame  phase          final spacing  rays     ms\n");
  for (int f = 0; f < moving + still; ++f) {
    const bool changed = f < moving;
    const Camera view = rotated_about(base, pivot, base.up, 0.02 * std::min(f, moving - 1));
    const ProgressiveStep step = progressive.next(view, changed);
    static const char* kPhase[] = {"moving", "refining", "building cine", "playing cine"};
    if (step.action == ProgressiveStep::Action::play_cine ||
        step.action == ProgressiveStep::Action::hold) {
      std::printf("%5d  %-13s  %s\n", f, kPhase[int(progressive.phase())],
                  step.action == ProgressiveStep::Action::hold
                      ? "hold"
                      : ("show cine " + std::to_string(step.cine_frame)).c_str());
      continue;
    }
    const auto a = std::chrono::steady_clock::now();
    RgbImage img =
        render_image(scene, renderer, step.camera, step.settings, frame, step.refines_previous);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
    progressive.frame_took(s);
    std::printf("%5d  %-13s  %13d  %7lld  %5.1f%s\n", f, kPhase[int(progressive.phase())],
                step.settings.sampling.final_spacing, static_cast<long long>(renderer.stats().rays),
                1e3 * s,
                step.action == ProgressiveStep::Action::render_cine
                    ? (" (cine " + std::to_string(step.cine_frame) + ")").c_str()
                    : "");
    if (step.action == ProgressiveStep::Action::render_cine) cine[size_t(step.cine_frame)] = img;
  }
  if (!out_prefix.empty())
    for (size_t k = 0; k < cine.size(); ++k)
      if (cine[k].width > 0) {
        const std::string path = out_prefix + "cine" + std::to_string(k) + ".png";
        write_png(path, cine[k]);
        std::fprintf(stderr, "wrote %s\n", path.c_str());
      }
  return 0;
}

}  // namespace vista
