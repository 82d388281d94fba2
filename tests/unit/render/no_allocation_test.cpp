// The real-time paths allocate nothing once started: a frame is cast with a counting global
// operator new armed, across the caller and the worker threads; the dose link's render and
// control sides likewise.
#include <gtest/gtest.h>

#include <atomic>

#include "firmware-host/dose_link/dose_link_client.h"
#include "render/frame_renderer.h"
#include "render/lines.h"
#include "tests/support/allocation_trap.h"
#include "tests/support/test_volumes.h"

namespace {
using vista::test::allocation_count;
using vista::test::allocation_trap_armed;
auto& armed = allocation_trap_armed;
auto& allocations = allocation_count;
}  // namespace

namespace vista {
namespace {

TEST(RenderPath, FramesAllocateNothing) {
  const GridGeometry g = test::cube_grid(24);
  test::IsoScene s(test::sampled_volume(
                       g, [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(11.5)); }),
                   {{9.0f, {1, 1, 1}, 0.4f}, {5.0f, {1, 0, 0}, 1.0f}});
  RenderVolume dose = test::sampled_volume(g, [](const glm::dvec3& p) { return p.x; });
  s.scene.dose = &dose;
  s.scene.dose_surfaces = {{12.0f, {0, 1, 0}, 0.5f}};
  Polygon cut;
  cut.vertices = clip_plane_to_box({{0, 0, 11.5}, {0, 0, 1}}, g.T_patient_index(), g.dims);
  cut.is_cut_plane = true;
  cut.finalize("cut");
  s.scene.polygons = {cut};
  s.scene.cut_plane.polygon_index = 0;
  s.scene.cut_plane.contour_levels = {6.0f, 12.0f};
  s.scene.cut_plane.contour_colors = {{1, 0, 0}, {0, 1, 0}};
  s.scene.lighting.lights = {{glm::dvec3(0, 0, 1), 1.0}};
  FrameRenderer renderer(3, 16);
  Frame frame;
  const Camera cam =
      perspective_camera({11.5, 11.5, -30}, {11.5, 11.5, 11.5}, {0, 1, 0}, 40, 64, 48);
  const std::vector<LineSegment> lines = {{{0, 0, 0}, {23, 23, 23}, {1, 1, 0}, 1.5f, 1.0f}};
  LineDepth line_depth;
  FrameSettings adaptive;
  adaptive.sampling.start_spacing = 16;
  adaptive.sampling.final_spacing = 1;
  FrameSettings coarse = adaptive;
  coarse.sampling.final_spacing = 4;
  coarse.filter = ResamplingFilter::bicubic;
  // Start-up: threads, tables, the lattice, the region grid, line scratch.
  renderer.render(s.scene, cam, adaptive, frame);
  draw_lines(lines, cam, frame.lattice, frame.spacing, frame.image, line_depth, renderer.pool());
  renderer.resolve(frame, glm::vec3(0.1f), frame.display);
  for (RenderMode mode : {RenderMode::isosurface, RenderMode::mip}) {
    for (WorkScheme scheme : {WorkScheme::regions, WorkScheme::scan_lines}) {
      s.scene.mode = mode;
      adaptive.scheme = coarse.scheme = scheme;
      allocations = 0;
      armed = true;
      for (int f = 0; f < 3; ++f) {
        if (f == 2)  // the progressive step: continue the coarse frame's lattice
          renderer.refine(s.scene, cam, adaptive, frame);
        else
          renderer.render(s.scene, cam, f == 1 ? coarse : adaptive, frame);
        draw_lines(lines, cam, frame.lattice, frame.spacing, frame.image, line_depth,
                   renderer.pool());
        renderer.resolve(frame, glm::vec3(0.1f), frame.display);
      }
      armed = false;
      EXPECT_EQ(allocations.load(), 0) << "mode " << int(mode) << " scheme " << int(scheme);
    }
  }
  EXPECT_GT(frame.image.at(32, 24).a, 0.0f);  // it did render something

  // A renderer started on coarse moving frames only (which build no entry bounds, as a
  // session's first frames while the head moves) must still refine without allocating: the
  // bounds' storage was made room for by the coarse frames.
  s.scene.mode = RenderMode::isosurface;
  FrameRenderer moving(2, 16);
  Frame first;
  moving.render(s.scene, cam, coarse, first);
  allocations = 0;
  armed = true;
  moving.render(s.scene, cam, adaptive, first);
  armed = false;
  EXPECT_EQ(allocations.load(), 0) << "the first still frame after coarse ones";
}

// The renderer's and the controller's sides of the dose link: taking the newest dose and
// queueing a beam edit (a long name included, which a copied std::string would allocate for),
// and a slab landing in a volume (the link thread's per-slice work).
TEST(DoseLinkPath, LatestSendEditAndSliceWritesAllocateNothing) {
  DoseLinkSettings ls;
  ls.engine.port = 1;  // never started: only the calling thread runs
  DoseLinkClient client(ls);
  igtl::BeamEdit e;
  e.beam.name = "a beam name far longer than any small-string buffer holds";
  e.beam.mlc.pairs = 40;
  for (int p = 0; p <= 40; ++p) e.beam.mlc.boundaries_mm[size_t(p)] = -100.0 + 5.0 * p;
  const GridGeometry g = test::cube_grid(24);
  RenderVolume v(g, std::vector<float>(size_t(g.voxel_count()), 0.0f));
  std::vector<float> slab(size_t(24 * 24 * 2), 1.5f);
  allocations = 0;
  armed = true;
  for (uint32_t k = 0; k < 80; ++k) {
    e.edit_id = k;
    client.send_edit(e);  // the ring fills at 64 and then refuses: both paths run
    (void)client.latest();
    v.write_slices(int(k % 22), 2, slab.data());
  }
  armed = false;
  EXPECT_EQ(allocations.load(), 0);
  EXPECT_EQ(v.max_value(), 1.5f);
  EXPECT_EQ(client.stats().edits_sent, 0u);  // nothing left this thread
}

TEST(RenderPath, TheTrapCountsAllocations) {
  allocations = 0;
  armed = true;
  auto* v = new std::vector<int>(100);
  armed = false;
  delete v;
  EXPECT_EQ(allocations.load(), 2);  // the vector object and its buffer
}

}  // namespace
}  // namespace vista
