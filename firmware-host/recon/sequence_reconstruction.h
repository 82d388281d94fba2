// Offline reconstruction of a recorded PLUS sweep with a PLUS device-set configuration: the
// calibration chain per frame, the output extent, pasting, as PLUS's VolumeReconstructor does,
// so results can be compared with PLUS's own.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>

#include "io/plus_config.h"
#include "io/plus_sequence.h"
#include "recon/frame_mask.h"
#include "recon/hole_filler.h"
#include "recon/slice_paster.h"
#include "recon/temporal_calibration.h"
#include "render/volume.h"

namespace vista {

struct SequenceReconstructionOptions {
  std::optional<glm::dvec3> spacing;  // overrides OutputSpacing
  std::optional<recon::Interpolation> interpolation;
  std::optional<recon::Compounding> compounding;
  // Tracker time minus video time for the same instant (seconds): each frame's poses are
  // interpolated at its timestamp plus this. 0 uses each frame's recorded transforms as is.
  double temporal_offset_s = 0.0;
  double max_gap_s = 0.1;  // never interpolate across a longer tracker gap
  int threads = 1;
  size_t leave_out_every = 0;  // k > 0: frames k-1, 2k-1, ... are left out (accuracy tests)
  // Hole filling: unset follows the configuration (FillHoles and its elements); an empty list
  // fills nothing.
  std::optional<std::vector<recon::HoleFillingStep>> hole_filling;
  std::optional<GridGeometry> grid;  // the output grid (reference frame) instead of the extent
  std::function<void(size_t done, size_t total)> progress;
};

// What each frame is placed with: ImageToReference (already composed with the stored-to-MF
// flip, so it maps stored pixel coordinates), and whether it could be placed.
enum class Placement : uint8_t {
  placed,
  image_invalid,      // the frame's image is marked invalid
  tracker_gap,        // a pose would bridge a gap in the tracker's samples
  invalid_transform,  // a transform on the chain is INVALID
  left_out,           // held out on purpose (leave-one-out)
  unresolved,         // no chain of transforms from the image to the reference
};
struct PlacedFrame {
  size_t index = 0;
  glm::dmat4 T_reference_pixel{1.0};
  Placement placement = Placement::unresolved;
  bool placed() const { return placement == Placement::placed; }
};

struct SequenceReconstruction {
  GridGeometry grid;
  std::vector<float> values, weights;
  std::vector<uint8_t> filled;  // with hole filling: 1 where a hole was given a value
  std::vector<PlacedFrame> frames;
  size_t frames_pasted = 0, frames_invalid = 0, frames_in_gap = 0, frames_left_out = 0;
  recon::PasteCounts pixels;
  double seconds = 0.0;  // pasting only
  double fill_seconds = 0.0;
  recon::HoleCounts holes;
  recon::Interpolation interpolation{};
  recon::Compounding compounding{};

  // The values as a volume (u8 rounded and clamped as PLUS writes them, or float).
  ScalarVolume volume_u8() const;
  ScalarVolume volume_f32() const;
};

// Where every frame goes: resolves ImageToReference per frame from the configuration's fixed
// transforms and the frame's tracked ones. Throws InputError when the configuration has no
// VolumeReconstruction or the frames cannot be connected at all.
std::vector<PlacedFrame> place_frames(const PlusSequence& s, const PlusConfig& c,
                                      const SequenceReconstructionOptions& o);
// The configuration's fan, and the mask of its clip rectangle and fan for the sequence's frames.
recon::FanSector fan_sector(const PlusVolumeReconstruction& v);
recon::FrameMask frame_mask(const PlusSequence& s, const PlusVolumeReconstruction& v);

SequenceReconstruction reconstruct_sequence(const PlusSequence& s, const PlusConfig& c,
                                            const SequenceReconstructionOptions& o = {});

// One frame pasted by `threads` threads, each a band of rows far enough from the others that
// no voxel gets pixels from two (the rows between bands are pasted after); ends the frame.
// What `vista recon --threads` runs.
recon::PasteCounts paste_frame(recon::ReconstructionVolume& volume, const uint8_t* pixels,
                               size_t row_stride, const recon::FrameMask& mask,
                               const glm::dmat4& T_reference_pixel, int threads);

// The configuration's HoleFillingElement list as steps (empty when FillHoles is OFF).
std::vector<recon::HoleFillingStep> hole_filling_steps(const PlusVolumeReconstruction& v);
recon::HoleKernel parse_hole_kernel(std::string_view plus_or_ours, const std::string& where);

// Temporal calibration from a recorded sweep of a flat target: the reflector's depth in each
// frame against the `tool`'s position along its main motion, both at the frames' timestamps.
recon::LagEstimate estimate_sequence_lag(const PlusSequence& s, const PlusVolumeReconstruction& v,
                                         const std::string& tool = "ProbeToTracker",
                                         double max_lag_s = 0.5);

recon::Interpolation parse_interpolation(std::string_view plus_or_ours, const std::string& where);
recon::Compounding parse_compounding(std::string_view plus_or_ours, const std::string& where);

}  // namespace vista
