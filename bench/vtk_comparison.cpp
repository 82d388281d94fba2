// Vista's side of the VTK comparison: unshaded DVR of the CThead scene's anatomy at 640 x 512
// with the scene's transfer function and view, timed on 1 and 2 threads, and the supersampled
// reference. Writes the images and a parameter file bench/vtk_reference.py renders from.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "bench/bench_support.h"
#include "io/png_file.h"

using namespace vista;
using namespace vista::bench;

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "build/vtk_comparison";
  std::filesystem::create_directories(out);
  std::string name;
  LoadedScene scene = load_bench_scene(RenderMode::dvr, &name);
  // VTK renders the anatomy alone: no beams, dose surfaces or structures.
  scene.lines.clear();
  scene.render.dose_surfaces.clear();
  for (StructureStyle& st : scene.render.structures) st.visible = false;
  const Camera cam = scene_cameras(scene, 640, 512)[0];
  const RenderScene& r = scene.render;
  FrameRenderer two(2), one(1);
  Frame frame;
  std::ofstream p(out / "params.txt");
  const GridGeometry& g = r.anatomy->geometry();
  p << "scene " << name << "\nmachine " << machine_description() << "\n";
  p << "dims " << g.dims.x << " " << g.dims.y << " " << g.dims.z << "\n";
  p << "spacing " << g.spacing.x << " " << g.spacing.y << " " << g.spacing.z << "\n";
  p << "origin " << g.origin.x << " " << g.origin.y << " " << g.origin.z << "\n";
  for (int c = 0; c < 3; ++c)
    p << "direction" << c << " " << g.direction[c].x << " " << g.direction[c].y << " "
      << g.direction[c].z << "\n";
  p << "eye " << cam.eye.x << " " << cam.eye.y << " " << cam.eye.z << "\n";
  const glm::dvec3 target = cam.eye + cam.forward * 100.0;
  p << "target " << target.x << " " << target.y << " " << target.z << "\n";
  p << "up " << cam.up.x << " " << cam.up.y << " " << cam.up.z << "\n";
  p << "fov_deg " << 2.0 * std::atan(cam.top / cam.focal) * 180.0 / M_PI << "\n";
  p << "size " << cam.width << " " << cam.height << "\n";
  p << "step_mm " << r.dvr_step_mm << "\n";
  p << "background " << r.background.x << " " << r.background.y << " " << r.background.z << "\n";
  for (const TransferPoint& pt : r.transfer_function.points())
    p << "tf " << pt.value << " " << pt.color.x << " " << pt.color.y << " " << pt.color.z << " "
      << pt.extinction_per_mm << "\n";
  const std::string raw = (out / "anatomy.f32").string();
  std::ofstream(raw, std::ios::binary)
      .write(reinterpret_cast<const char*>(r.anatomy->data()),
             std::streamsize(g.voxel_count() * int64_t(sizeof(float))));
  p << "raw " << raw << "\n";
  struct Config {
    const char* label;
    FrameRenderer* renderer;
    FrameSettings settings;
  };
  FrameSettings adaptive;
  adaptive.sampling.threshold = 1.0f / 64;
  const Config configs[] = {{"every_pixel_1", &one, FrameSettings::every_pixel()},
                            {"every_pixel_2", &two, FrameSettings::every_pixel()},
                            {"adaptive_1", &one, adaptive},
                            {"adaptive_2", &two, adaptive}};
  for (const Config& c : configs) {
    const double s = median_seconds(5, [&] { c.renderer->render(r, cam, c.settings, frame); });
    p << "vista_ms_" << c.label << " " << 1e3 * s << "\n";
    write_png(out / (std::string("vista_") + c.label + ".png"), resolve(frame.image, r.background));
    std::printf("vista %-14s %.1f ms (%lld rays)\n", c.label, 1e3 * s,
                static_cast<long long>(c.renderer->stats().rays));
  }
  scene.render.dvr_step_mm = 0.1f;
  scene.render.opacity_cutoff = 1.0f;
  const ColorImage reference = supersampled(scene, cam, 2, two);
  write_png(out / "reference.png", resolve(reference, r.background));
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
