// Adaptive-progressive refinement (VISTAnet section 4.2): coarse frames while anything
// changes, refinement to full resolution when it stops, then a rocking cine loop.
#pragma once

#include <cstdint>

#include "render/camera.h"
#include "render/frame_renderer.h"

namespace vista {

struct ProgressiveSettings {
  int moving_spacing = 4;       // where refinement stops while the view or scene changes
  double target_frame_s = 0.0;  // > 0: adjust moving_spacing to stay near this frame time
  int cine_frames = 7;          // full-resolution frames of the rocking loop (0: none)
  double cine_amplitude_deg = 3.0;
  // Start spacing, threshold, filter and scheme of every frame; the final spacing is the
  // schedule's.
  FrameSettings frame;
};

// What the display should do this frame.
struct ProgressiveStep {
  enum class Action : uint8_t {
    render,       // render `settings` from `camera` and show it
    render_cine,  // render full-resolution cine frame `cine_frame` from `camera`, keep it, show it
    play_cine,    // show kept cine frame `cine_frame` again; nothing to render
    hold,         // refined and no cine loop: keep showing the last frame
  };
  Action action = Action::render;
  // The view has not changed since the last rendered frame, which this one refines: pass to
  // FrameRenderer::refine so that frame's samples are kept.
  bool refines_previous = false;
  FrameSettings settings;
  Camera camera;
  int cine_frame = 0;
};

class ProgressiveRefinement {
 public:
  enum class Phase : uint8_t { moving, refining, building_cine, playing_cine };

  // `pivot` is the point the cine loop rocks about (the scene's centre).
  ProgressiveRefinement(const ProgressiveSettings& settings, const glm::dvec3& pivot);

  // Call once per displayed frame. `changed`: whether the view or the scene differs from the
  // previous call's; any change restarts at coarse frames.
  ProgressiveStep next(const Camera& view, bool changed);
  // The time the last rendered frame took, for the target frame time.
  void frame_took(double seconds);

  Phase phase() const { return phase_; }
  int moving_spacing() const { return moving_spacing_; }
  // Rocking angle of cine frame k, radians: one period of a sine over the loop.
  double cine_angle(int k) const;

 private:
  ProgressiveSettings settings_;
  glm::dvec3 pivot_;
  Phase phase_ = Phase::moving;
  int moving_spacing_;
  int spacing_;  // final spacing of the frame last asked for
  int cine_index_ = 0;
  bool started_ = false;
};

}  // namespace vista
