// Reconstruction of whole sweeps: the SpinePhantomFreehand recording's grid against the
// calibration chain worked out independently, a synthetic sweep across a known phantom
// (with an INVALID transform, near-orthonormal tracker rotations, a duplicate timestamp and a
// video lag), and pose interpolation on PLUS's TransformInterpolationTest recording.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "core/rt/pose_history.h"
#include "firmware-host/recon/sequence_reconstruction.h"
#include "io/data_directory.h"
#include "recon/calibration_chain.h"
#include "tests/support/shared_sequences.h"
#include "tests/support/synthetic_sweep.h"

namespace vista {
namespace {

TEST(SequenceReconstruction, SpinePhantomGridIsTheOneItsCalibrationChainImplies) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  const PlusSequence& s = *test::spine_phantom();
  const PlusConfig c = read_plus_config(
      test::shared_us_file("PlusDeviceSet_SpinePhantomFreehandReconstructionOnly.xml"));
  const glm::dmat4* image_to_probe = c.transform("Image", "Probe");
  ASSERT_NE(image_to_probe, nullptr);
  // ImageToReference = inverse(ReferenceToTracker) * ProbeToTracker * ImageToProbe, applied to
  // the clip rectangle's corners (the whole 820 x 616 frame) of every frame.
  glm::dvec3 lo(1e30), hi(-1e30);
  for (const PlusFrame& f : s.frames) {
    const glm::dmat4 m = glm::inverse(f.transforms.at("ReferenceToTracker").matrix) *
                         f.transforms.at("ProbeToTracker").matrix * *image_to_probe;
    for (double x : {0.0, 819.0})
      for (double y : {0.0, 615.0}) {
        const glm::dvec3 p(m * glm::dvec4(x, y, 0, 1));
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
  }
  const SequenceReconstruction r = reconstruct_sequence(s, c);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(r.grid.origin[a], lo[a], 1e-9) << a;
    EXPECT_EQ(r.grid.dims[a], int(std::ceil((hi[a] - lo[a]) / 0.5)) + 1) << a;
  }
  EXPECT_EQ(r.grid.spacing, glm::dvec3(0.5));
  EXPECT_EQ(r.frames_pasted, 21u);
  EXPECT_EQ(r.pixels.inserted, 21u * 820u * 616u);  // every pixel lands inside its own grid
  EXPECT_EQ(r.pixels.outside, 0u);
  EXPECT_EQ(r.interpolation, recon::Interpolation::linear);  // as the configuration says
  EXPECT_EQ(r.compounding, recon::Compounding::mean);
  // Bright echoes survive: the brightest voxel is within the brightest pixels' range.
  EXPECT_GT(*std::max_element(r.values.begin(), r.values.end()), 200.0f);
}

// Mean and largest |reconstructed - phantom| over the voxels that received weight, away from
// the sweep's borders (where a voxel sees one side only).
std::pair<double, double> error_against_phantom(const SequenceReconstruction& r) {
  double sum = 0, worst = 0;
  size_t n = 0;
  const glm::ivec3 d = r.grid.dims;
  for (int k = 4; k < d.z - 4; ++k)
    for (int j = 4; j < d.y - 4; ++j)
      for (int i = 4; i < d.x - 4; ++i) {
        const size_t o = size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k));
        if (r.weights[o] < 0.5f) continue;
        const double e =
            std::abs(r.values[o] - test::phantom(r.grid.patient_from_index({i, j, k})));
        sum += e;
        worst = std::max(worst, e);
        ++n;
      }
  EXPECT_GT(n, 10000u);
  std::printf("  |reconstructed - phantom| over %zu voxels: mean %.3f, worst %.2f grey levels\n", n,
              sum / double(std::max<size_t>(n, 1)), worst);
  return {sum / double(std::max<size_t>(n, 1)), worst};
}

TEST(SequenceReconstruction, SyntheticSweepReconstructsTheKnownPhantom) {
  const test::Sweep w = test::make_sweep(0.0, false);
  for (auto in : {recon::Interpolation::nearest, recon::Interpolation::linear}) {
    SequenceReconstructionOptions o;
    o.interpolation = in;
    const SequenceReconstruction r = reconstruct_sequence(w.sequence, w.config, o);
    const auto [mean, worst] = error_against_phantom(r);
    // Stated tolerance: 0.3 grey levels on average, 2 at worst (pixels are 8-bit, so rounding
    // alone is 0.25 on average; nearest places a pixel up to 0.43 mm from the voxel centre
    // where the phantom changes up to 10 grey levels per mm; measured 0.13 and 0.8).
    EXPECT_LT(mean, 0.3) << recon::interpolation_name(in);
    EXPECT_LT(worst, 2.0) << recon::interpolation_name(in);
    EXPECT_EQ(r.frames_pasted, 81u);
  }
}

TEST(SequenceReconstruction, InvalidTransformsAreSkippedAndRoundOffDoesNotMatter) {
  const test::Sweep clean = test::make_sweep(0.0, false), damaged = test::make_sweep(0.0, true);
  const SequenceReconstruction a = reconstruct_sequence(clean.sequence, clean.config);
  const SequenceReconstruction b = reconstruct_sequence(damaged.sequence, damaged.config);
  EXPECT_EQ(b.frames_invalid, 1u);  // frame 20's INVALID identity is never pasted
  EXPECT_EQ(b.frames_pasted, 80u);
  EXPECT_FALSE(b.frames[20].placed());
  EXPECT_EQ(a.grid.dims, b.grid.dims);  // nor does it stretch the grid to the tracker origin
  const auto [mean, worst] = error_against_phantom(b);
  EXPECT_LT(mean, 0.3);
  EXPECT_LT(worst, 2.0);
}

TEST(SequenceReconstruction, TemporalOffsetUndoesAVideoLag) {
  // Images lag the tracker by 40 ms: at 20 mm/s each frame is pasted 0.8 mm off.
  const test::Sweep w = test::make_sweep(0.040, true);
  SequenceReconstructionOptions o;
  const auto off = error_against_phantom(reconstruct_sequence(w.sequence, w.config, o));
  o.temporal_offset_s = 0.040;
  const SequenceReconstruction r = reconstruct_sequence(w.sequence, w.config, o);
  const auto on = error_against_phantom(r);
  EXPECT_GT(off.first, 5.0 * on.first);
  EXPECT_LT(on.first, 0.3);
  // Interpolating at t + 40 ms needs samples on both sides: the last frames cannot be placed,
  // and neither can those whose bracket holds the INVALID sample; the duplicate stands.
  EXPECT_GE(r.frames_invalid, 3u);
  EXPECT_LE(r.frames_invalid, 8u);
}

TEST(SequenceReconstruction, PoseInterpolationNeverBridgesAnInvalidSampleAndStaysSmooth) {
  const auto path = test::shared_us_file("TransformInterpolationTest.igs.mha");
  if (path.empty() || !std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found";
  const PlusSequence s = read_plus_sequence(path);
  rt::PoseHistory h(s.frames.size() + 1, {int64_t(1e9), 0});
  std::vector<TimedPose> samples;
  for (const PlusFrame& f : s.frames) {
    TimedPose p;
    p.t_ns = int64_t(std::llround(f.timestamp_s * 1e9));
    const PlusTransform& t = f.transforms.at("ProbeToTracker");
    p.valid = t.valid && recon::rigid_pose_from_matrix(t.matrix, &p.pose);
    if (h.push(p)) samples.push_back(p);
  }
  ASSERT_GT(samples.size(), 400u);
  size_t invalid = 0, refused = 0;
  for (size_t n = 0; n + 1 < samples.size(); ++n) {
    const TimedPose &a = samples[n], &b = samples[n + 1];
    const double seg = glm::length(b.pose.position - a.pose.position);
    const double seg_angle = angle_between(a.pose.orientation, b.pose.orientation);
    glm::dvec3 prev_p(0.0);
    glm::dquat prev_q(1, 0, 0, 0);
    const int steps = 10;
    for (int m = 0; m <= steps; ++m) {
      const int64_t t = a.t_ns + (b.t_ns - a.t_ns) * m / steps;
      Pose p;
      const rt::PoseLookup r = h.at(t, &p);
      if (!a.valid || !b.valid) {
        // An exact hit on a valid end may answer; anything strictly between must not.
        if (m > 0 && m < steps) {
          EXPECT_NE(r, rt::PoseLookup::ok) << "bridged sample " << n;
        }
        refused += r != rt::PoseLookup::ok;
        continue;
      }
      ASSERT_EQ(r, rt::PoseLookup::ok) << n << " " << m;
      EXPECT_NEAR(glm::length(p.orientation), 1.0, 1e-12);
      if (m > 0) {
        // Steps are the segment's tenth, in position and in angle: no jumps inside a segment.
        EXPECT_LE(glm::length(p.position - prev_p), seg / steps + 1e-9);
        // Normalised lerp (the small-angle branch) keeps the speed to a part in 10^5.
        EXPECT_LE(angle_between(prev_q, p.orientation), seg_angle / steps * 1.001 + 1e-9);
      }
      prev_p = p.position;
      prev_q = p.orientation;
    }
    invalid += !a.valid;
  }
  EXPECT_EQ(invalid, 1u);  // frame 7's ProbeToTracker is INVALID
  EXPECT_GE(refused, 18u);
}

}  // namespace
}  // namespace vista
