// The refinement schedule: moving, refining level by level, building then playing the cine.
#include "render/progressive_refinement.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vista {

ProgressiveRefinement::ProgressiveRefinement(const ProgressiveSettings& settings,
                                             const glm::dvec3& pivot)
    : settings_(settings), pivot_(pivot), moving_spacing_(settings.moving_spacing) {
  AdaptiveSettings check = settings.frame.sampling;
  check.final_spacing = settings.moving_spacing;
  validate_adaptive_settings(check);
  if (settings.cine_frames < 0 || settings.cine_frames > 64)
    throw InputError("progressive refinement", "cine frames must be 0 to 64");
  spacing_ = moving_spacing_;
}

double ProgressiveRefinement::cine_angle(int k) const {
  constexpr double kPi = 3.14159265358979323846;
  const double amplitude = settings_.cine_amplitude_deg * kPi / 180.0;
  return amplitude * std::sin(2.0 * kPi * k / std::max(1, settings_.cine_frames));
}

ProgressiveStep ProgressiveRefinement::next(const Camera& view, bool changed) {
  ProgressiveStep step;
  step.settings = settings_.frame;
  step.camera = view;
  if (changed || !started_) {
    started_ = true;
    phase_ = Phase::moving;
    spacing_ = moving_spacing_;
    step.settings.sampling.final_spacing = spacing_;
    return step;
  }
  if (phase_ == Phase::moving) {
    // Still since the last coarse frame: refine from one level below it.
    phase_ = Phase::refining;
    spacing_ = std::max(1, moving_spacing_ / 2);
  }
  switch (phase_) {
    case Phase::refining:
      step.settings.sampling.final_spacing = spacing_;
      step.refines_previous = true;
      if (spacing_ > 1) {
        spacing_ /= 2;
      } else {
        // The fully refined frame is also the cine loop's unrotated frame 0.
        phase_ = settings_.cine_frames > 1 ? Phase::building_cine : Phase::playing_cine;
        cine_index_ = 1;
        if (settings_.cine_frames > 0) step.action = ProgressiveStep::Action::render_cine;
        step.cine_frame = 0;
      }
      return step;
    case Phase::building_cine:
      step.action = ProgressiveStep::Action::render_cine;
      step.cine_frame = cine_index_;
      step.settings.sampling.final_spacing = 1;
      step.camera = rotated_about(view, pivot_, view.up, cine_angle(cine_index_));
      if (++cine_index_ == settings_.cine_frames) {
        phase_ = Phase::playing_cine;
        cine_index_ = 0;
      }
      return step;
    case Phase::playing_cine:
    default:
      if (settings_.cine_frames == 0) {
        step.action = ProgressiveStep::Action::hold;
        return step;
      }
      step.action = ProgressiveStep::Action::play_cine;
      step.cine_frame = cine_index_;
      cine_index_ = (cine_index_ + 1) % settings_.cine_frames;
      return step;
  }
}

void ProgressiveRefinement::frame_took(double seconds) {
  // Only moving frames set the moving level; the last step was one while the phase says so.
  if (!(settings_.target_frame_s > 0.0) || !started_ || phase_ != Phase::moving) return;
  // One level finer costs about four times the rays where the image is busy and less where
  // it is not; the band between a quarter and the whole target keeps the level steady.
  if (seconds > settings_.target_frame_s &&
      moving_spacing_ < settings_.frame.sampling.start_spacing)
    moving_spacing_ *= 2;
  else if (seconds < 0.25 * settings_.target_frame_s && moving_spacing_ > 1)
    moving_spacing_ /= 2;
}

}  // namespace vista
