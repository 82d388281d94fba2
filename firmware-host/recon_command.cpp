// Reads the sweep and the configuration, reconstructs, writes, and reports what PLUS users
// compare: grid origin, extent and spacing, frames used and skipped, pixels pasted, speed.
#include "firmware-host/recon_command.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "firmware-host/recon/sequence_reconstruction.h"
#include "io/metaimage.h"

namespace vista {

int run_recon(const ReconCommand& c) {
  const PlusSequence s = read_plus_sequence(c.sequence);
  const PlusConfig config = read_plus_config(c.config);
  SequenceReconstructionOptions o;
  if (c.spacing_mm) o.spacing = glm::dvec3(*c.spacing_mm);
  if (!c.interpolation.empty()) o.interpolation = parse_interpolation(c.interpolation, "--method");
  if (!c.compounding.empty()) o.compounding = parse_compounding(c.compounding, "--compounding");
  o.temporal_offset_s = c.temporal_offset_ms / 1000.0;
  if (c.estimate_lag) {
    const recon::LagEstimate e = estimate_sequence_lag(s, *config.reconstruction);
    if (!e.ok) throw InputError(c.sequence, "temporal calibration failed: " + e.why);
    std::printf(
        "temporal calibration: tracker time - video time = %+.1f ms (correlation %.4f); "
        "used as the temporal offset\n",
        e.lag_s * 1e3, e.correlation);
    o.temporal_offset_s = e.lag_s;
  }
  if (c.fill == "none") {
    o.hole_filling.emplace();
  } else if (!c.fill.empty() && c.fill != "config") {
    recon::HoleFillingStep step;
    step.kernel = parse_hole_kernel(c.fill, "--fill");
    step.size = c.fill_size;
    step.stdev = c.fill_size / 3.0;
    step.stick_length = c.fill_size;
    o.hole_filling = std::vector<recon::HoleFillingStep>{step};
  }
  o.threads = c.threads;
  if (!c.quiet)
    o.progress = [](size_t done, size_t total) {
      std::fprintf(stderr, "\rrecon: frame %zu of %zu", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };
  const SequenceReconstruction r = reconstruct_sequence(s, config, o);
  const GridGeometry& g = r.grid;
  std::printf("%s: %zu frames of %d x %d, %s interpolation, %s compounding\n", c.sequence.c_str(),
              s.frames.size(), s.width, s.height, recon::interpolation_name(r.interpolation),
              recon::compounding_name(r.compounding));
  std::printf(
      "grid: origin (%.4f, %.4f, %.4f) mm, spacing (%.3f, %.3f, %.3f) mm, %d x %d x %d "
      "voxels (PLUS OutputExtent 0 %d 0 %d 0 %d)\n",
      g.origin.x, g.origin.y, g.origin.z, g.spacing.x, g.spacing.y, g.spacing.z, g.dims.x, g.dims.y,
      g.dims.z, g.dims.x - 1, g.dims.y - 1, g.dims.z - 1);
  size_t filled = 0;
  for (float w : r.weights) filled += w > 0.0f;
  std::printf(
      "frames pasted %zu, skipped: invalid %zu, tracker gap %zu; pixels pasted %llu, "
      "outside the grid %llu; voxels hit %.1f %%\n",
      r.frames_pasted, r.frames_invalid, r.frames_in_gap,
      static_cast<unsigned long long>(r.pixels.inserted),
      static_cast<unsigned long long>(r.pixels.outside),
      100.0 * double(filled) / double(std::max<size_t>(1, r.weights.size())));
  std::printf("pasting: %.3f s, %.1f frames/s, %.2f ms/frame (%d thread%s)\n", r.seconds,
              double(r.frames_pasted) / std::max(r.seconds, 1e-9),
              1000.0 * r.seconds / double(std::max<size_t>(1, r.frames_pasted)), c.threads,
              c.threads == 1 ? "" : "s");
  if (r.holes.examined > 0)
    std::printf("hole filling: %llu of %llu holes filled in %.3f s\n",
                static_cast<unsigned long long>(r.holes.filled),
                static_cast<unsigned long long>(r.holes.examined), r.fill_seconds);
  else
    std::printf("hole filling: off\n");
  write_metaimage(c.output, c.float_output ? r.volume_f32() : r.volume_u8());
  std::printf("wrote %s\n", c.output.c_str());
  if (c.weights) {
    ScalarVolume w;
    w.geometry = g;
    w.voxels = r.weights;
    std::filesystem::path p(c.output);
    p.replace_filename(p.stem().string() + "_weights.mha");
    write_metaimage(p, w);
    std::printf("wrote %s\n", p.string().c_str());
  }
  return 0;
}

}  // namespace vista
