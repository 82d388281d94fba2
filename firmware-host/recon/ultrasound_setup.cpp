// The description's choices over the configuration's; the sweep's extent as `vista recon`
// computes it, so a live session and an offline reconstruction share one grid.
#include "firmware-host/recon/ultrasound_setup.h"

#include "core/error.h"
#include "firmware-host/recon/sequence_reconstruction.h"
#include "recon/output_extent.h"

namespace vista {

std::string tool_frame(const std::string& tool) {
  return tool.substr(0, tool.find("To"));
}

GridGeometry UltrasoundSetup::patient_grid() const {
  GridGeometry g = grid;
  const glm::dmat4& T = description.T_patient_reference;
  g.origin = glm::dvec3(T * glm::dvec4(grid.origin, 1.0));
  g.direction = glm::dmat3(T) * grid.direction;
  return g;
}

UltrasoundSetup prepare_ultrasound(const UltrasoundDescription& d) {
  UltrasoundSetup s;
  s.description = d;
  try {
    s.config = read_plus_config(d.config);
    if (!s.config.reconstruction) throw InputError(d.config, "has no VolumeReconstruction element");
    const PlusVolumeReconstruction& v = *s.config.reconstruction;
    const std::string probe = tool_frame(d.probe_tool);
    const glm::dmat4* cal = s.config.transform(v.image_frame, probe);
    if (!cal)
      throw InputError(d.config, "defines no " + v.image_frame + "To" + probe +
                                     " transform (the probe calibration)");
    s.image_to_probe = *cal;
    s.clip = {v.clip_origin, v.clip_size};
    s.fan = fan_sector(v);
    s.interpolation = parse_interpolation(
        d.interpolation.empty() ? v.interpolation : d.interpolation, "interpolation");
    s.compounding =
        parse_compounding(d.compounding.empty() ? v.compounding : d.compounding, "compounding");
    if (d.fill.empty() || d.fill == "config") {
      s.hole_filling = hole_filling_steps(v);
    } else if (d.fill != "none") {
      recon::HoleFillingStep step;
      step.kernel = parse_hole_kernel(d.fill, "fill");
      s.hole_filling = {step};
    }
    const glm::dvec3 spacing = d.spacing_mm ? glm::dvec3(*d.spacing_mm) : v.output_spacing;
    if (d.source == UltrasoundDescription::Source::sequence) {
      s.sequence = std::make_shared<PlusSequence>(read_plus_sequence(d.path));
      if (s.sequence->frames.empty()) throw InputError(d.path, "holds no frames");
    }
    if (d.origin) {
      s.grid.origin = *d.origin;
      s.grid.spacing = spacing;
      for (int a = 0; a < 3; ++a)
        s.grid.dims[a] = std::max(2, int(std::ceil((*d.size_mm)[a] / spacing[a])) + 1);
      if (s.grid.voxel_count() > (int64_t(1) << 30))
        throw InputError(d.where, "the grid exceeds 2^30 voxels; use a coarser spacing_mm");
    } else {
      SequenceReconstructionOptions o;
      o.temporal_offset_s = d.temporal_offset_ms / 1000.0;
      std::vector<glm::dmat4> placed;
      for (const PlacedFrame& f : place_frames(*s.sequence, s.config, o))
        if (f.placed()) placed.push_back(f.T_reference_pixel);
      s.grid = recon::output_extent(placed, frame_mask(*s.sequence, v), spacing);
    }
  } catch (const InputError& e) {
    throw InputError(d.where, e.what());
  }
  return s;
}

std::unique_ptr<RenderVolume> reconstruct_ultrasound(const UltrasoundSetup& s) {
  if (!s.sequence) return nullptr;
  SequenceReconstructionOptions o;
  o.interpolation = s.interpolation;
  o.compounding = s.compounding;
  o.hole_filling = s.hole_filling;
  o.temporal_offset_s = s.description.temporal_offset_ms / 1000.0;
  o.grid = s.grid;
  const SequenceReconstruction r = reconstruct_sequence(*s.sequence, s.config, o);
  return std::make_unique<RenderVolume>(s.patient_grid(), r.values);
}

}  // namespace vista
