// Freehand reconstruction accuracy against time, by leave-one-out interpolation: reconstruct
// a sweep without every k-th frame, then compare each held-out frame's pixels with the volume
// resampled (trilinearly) where they lie. For each method (pixel nearest / trilinear, each
// hole-filling kernel, and voxel nearest neighbour) the mean absolute error in grey levels,
// the share of held-out pixels the volume covers, and the reconstruction time. Markdown to
// stdout. Sweeps: a synthetic one across a known smooth phantom, and PLUS's SpinePhantomFreehand
// when the shared data is there.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "bench/bench_support.h"
#include "firmware-host/recon/sequence_reconstruction.h"
#include "firmware-host/session/scene_loader.h"
#include "io/data_directory.h"
#include "recon/voxel_nearest.h"
#include "tests/support/synthetic_sweep.h"

namespace {
using namespace vista;

struct Method {
  std::string name;
  recon::Interpolation interpolation = recon::Interpolation::nearest;
  std::vector<recon::HoleFillingStep> fill;
  bool voxel_based = false;
};

struct Score {
  double mean_error = 0, coverage = 0, seconds = 0;
};

// The volume's trilinear value at p (reference mm) when all eight corners hold a value.
bool sample(const GridGeometry& g, const std::vector<float>& values,
            const std::vector<float>& weights, const std::vector<uint8_t>& filled,
            const glm::dvec3& p, double* out) {
  const glm::dvec3 q = g.index_from_patient(p);
  const glm::ivec3 d = g.dims;
  if (!(q.x >= 0 && q.y >= 0 && q.z >= 0 && q.x <= d.x - 1 && q.y <= d.y - 1 && q.z <= d.z - 1))
    return false;
  const int i = std::min(int(q.x), d.x - 2), j = std::min(int(q.y), d.y - 2),
            k = std::min(int(q.z), d.z - 2);
  const double fx = q.x - i, fy = q.y - j, fz = q.z - k;
  double v = 0;
  for (int c = 0; c < 8; ++c) {
    const size_t o = size_t(i + (c & 1)) + size_t(d.x) * (size_t(j + ((c >> 1) & 1)) +
                                                          size_t(d.y) * size_t(k + (c >> 2)));
    if (!(weights[o] > 0.0f) && (filled.empty() || !filled[o])) return false;
    v += ((c & 1) ? fx : 1 - fx) * ((c & 2) ? fy : 1 - fy) * ((c & 4) ? fz : 1 - fz) * values[o];
  }
  *out = v;
  return true;
}

Score leave_out(const PlusSequence& s, const PlusConfig& c, size_t k, const Method& m,
                double vnn_reach_mm) {
  SequenceReconstructionOptions o;
  o.leave_out_every = k;
  o.interpolation = m.interpolation;
  o.compounding = recon::Compounding::mean;
  o.hole_filling = m.fill;
  Score score;
  SequenceReconstruction r;
  const recon::FrameMask mask = frame_mask(s, *c.reconstruction);
  if (m.voxel_based) {
    // The grid the pixel methods use, then the voxel-based fill of it.
    o.hole_filling = std::vector<recon::HoleFillingStep>{};
    r = reconstruct_sequence(s, c, o);
    std::vector<recon::FrameImage> frames;
    for (const PlacedFrame& f : r.frames)
      if (f.placed())
        frames.push_back({s.frame_pixels(f.index).data(), size_t(s.width), f.T_reference_pixel});
    const auto t0 = std::chrono::steady_clock::now();
    recon::voxel_nearest(r.grid, frames, mask, vnn_reach_mm, &r.values, &r.weights);
    score.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    r = reconstruct_sequence(s, c, o);
    score.seconds = r.seconds + r.fill_seconds;
  }
  double sum = 0;
  size_t n = 0, tried = 0;
  for (const PlacedFrame& f : r.frames) {
    if (f.placement != Placement::left_out) continue;
    const uint8_t* px = s.frame_pixels(f.index).data();
    for (int y = 0; y < s.height; y += 2)
      for (int x = 0; x < s.width; x += 2) {
        if (!mask.inside(x, y)) continue;
        ++tried;
        double v;
        const glm::dvec3 p(f.T_reference_pixel * glm::dvec4(x, y, 0, 1));
        if (!sample(r.grid, r.values, r.weights, r.filled, p, &v)) continue;
        sum += std::abs(v - double(px[size_t(y) * size_t(s.width) + size_t(x)]));
        ++n;
      }
  }
  score.mean_error = n ? sum / double(n) : NAN;
  score.coverage = tried ? double(n) / double(tried) : 0;
  return score;
}

void table(const char* title, const PlusSequence& s, const PlusConfig& c, size_t k,
           double vnn_reach_mm) {
  auto step = [](recon::HoleKernel kernel, int size, double stdev, int stick = 9) {
    recon::HoleFillingStep f;
    f.kernel = kernel;
    f.size = size;
    f.stdev = stdev;
    f.stick_length = stick;
    return f;
  };
  using K = recon::HoleKernel;
  const recon::Interpolation N = recon::Interpolation::nearest, L = recon::Interpolation::linear;
  const std::vector<Method> methods = {
      {"pixel nearest, no filling", N, {}},
      {"pixel trilinear, no filling", L, {}},
      {"pixel nearest + nearest 3", N, {step(K::nearest, 3, 1)}},
      {"pixel nearest + gaussian 3 (sigma 1)", N, {step(K::gaussian, 3, 1)}},
      {"pixel nearest + gaussian 5 (sigma 1.5)", N, {step(K::gaussian, 5, 1.5)}},
      {"pixel nearest + gaussian accumulation 3", N, {step(K::gaussian_accumulation, 3, 1)}},
      {"pixel nearest + inverse distance 5", N, {step(K::inverse_distance, 5, 1)}},
      {"pixel nearest + stick 9", N, {step(K::stick, 3, 1, 9)}},
      {"pixel trilinear + gaussian 3 (sigma 1)", L, {step(K::gaussian, 3, 1)}},
      {"pixel trilinear + stick 9", L, {step(K::stick, 3, 1, 9)}},
      {"pixel trilinear + gaussian 3, then stick 9",
       L,
       {step(K::gaussian, 3, 1), step(K::stick, 3, 1, 9)}},
      {"voxel nearest neighbour (VNN)", N, {}, true},
  };
  std::printf("\n### %s: every %zu%s frame held out\n\n", title, k,
              k == 2   ? "nd"
              : k == 3 ? "rd"
                       : "th");
  std::printf("| method | mean abs error (grey levels) | held-out pixels covered | time (s) |\n");
  std::printf("|---|---|---|---|\n");
  for (const Method& m : methods) {
    const Score sc = leave_out(s, c, k, m, vnn_reach_mm);
    std::printf("| %s | %.2f | %.1f %% | %.3f |\n", m.name.c_str(), sc.mean_error,
                100.0 * sc.coverage, sc.seconds);
    std::fflush(stdout);
  }
}

}  // namespace

// The echoes' own DVR: its step against time, every pixel, on the spine scene, against a
// 0.05 mm step (early termination as in the session, so the table isolates the step).
void dvr_step_table() {
  SceneDescription d =
      load_scene_description(std::string(VISTA_SOURCE_DIR) + "/scenes/spine_ultrasound_dvr.toml");
  LoadedScene scene = load_scene(d);
  const Camera cam = scene_cameras(scene, 480, 360)[0];
  resolve_lights(scene, cam);
  FrameRenderer renderer(1);
  Frame frame;
  const FrameSettings every = FrameSettings::every_pixel();
  auto render = [&](float step, float cutoff) {
    scene.render.ultrasound_step_mm = step;
    scene.render.opacity_cutoff = cutoff;
    const double sec =
        bench::median_seconds(3, [&] { renderer.render(scene.render, cam, every, frame); });
    return sec;
  };
  render(0.05f, 0.98f);
  const ColorImage reference = frame.image;
  std::printf(
      "\n### Ultrasound DVR step (scenes/spine_ultrasound_dvr.toml, 480 x 360, every pixel, one "
      "thread; reference: a 0.05 mm step, the same 0.98 early termination)\n\n"
      "| step (mm) | frame (ms) | PSNR (dB) | max error (8-bit levels) |\n|---|---|---|---|\n");
  for (float step : {2.0f, 1.0f, 0.5f, 0.25f, 0.125f}) {
    const double sec = render(step, 0.98f);
    const bench::ImageError e = bench::image_error(frame.image, reference, scene.render.background);
    std::printf("| %.3g | %.1f | %.2f | %.0f |\n", double(step), 1e3 * sec, e.psnr_db,
                e.max_abs_levels);
  }
  // The peer: the same sweep drawn as the isosurface of spine_ultrasound.toml.
  SceneDescription iso_d =
      load_scene_description(std::string(VISTA_SOURCE_DIR) + "/scenes/spine_ultrasound.toml");
  LoadedScene iso = load_scene(iso_d);
  resolve_lights(iso, cam);
  const double iso_s =
      bench::median_seconds(3, [&] { renderer.render(iso.render, cam, every, frame); });
  std::printf(
      "\nThe isosurface (value 150) of the same volume, same camera and settings: %.1f ms.\n",
      1e3 * iso_s);
}

int main() {
  std::printf("## Freehand reconstruction: leave-one-out interpolation error against time\n");
  std::printf(
      "\nOne thread; 0.5 mm grid; mean compounding; time is pasting plus hole filling (VNN: "
      "its voxel pass).\n");
  const test::Sweep dense = test::make_sweep(0.0, false, 81),
                    sparse = test::make_sweep(0.0, false, 21, 0.05);
  table("Synthetic sweep (81 frames of 120 x 100, 0.2 mm pixels, 0.25 mm apart)", dense.sequence,
        dense.config, 2, 1.0);
  table("Synthetic sweep (21 frames, 1 mm apart)", sparse.sequence, sparse.config, 2, 2.5);
  const auto data = find_data_directory(VISTA_SOURCE_DIR);
  if (data && std::filesystem::exists(*data / "us/SpinePhantomFreehand.igs.mha")) {
    const PlusSequence s = read_plus_sequence(*data / "us/SpinePhantomFreehand.igs.mha");
    const PlusConfig c =
        read_plus_config(*data / "us/PlusDeviceSet_SpinePhantomFreehandReconstructionOnly.xml");
    table("SpinePhantomFreehand (21 frames of 820 x 616, PLUS's calibration)", s, c, 3, 5.0);
    dvr_step_table();
  } else {
    std::printf("\n(SpinePhantomFreehand skipped: shared data not found)\n");
  }
  return 0;
}
