// Vista's side of the VTK comparison on the peers' orbit scene (scenes/orbit.toml): every-pixel
// frames of N orbit views in each mode (bone isosurface, shaded DVR, MIP) timed on 1 and 2
// threads, and for a few views Vista's image and a supersampled reference. Writes what
// bench/vtk_reference.py needs to render the same views with VTK 9.1 in the same run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "bench/bench_support.h"
#include "io/png_file.h"
#include "render/resolve.h"

using namespace vista;
using namespace vista::bench;

namespace {
const char* mode_key(RenderMode m) {
  return m == RenderMode::isosurface ? "iso" : (m == RenderMode::mip ? "mip" : "dvr");
}
}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "build/vtk_comparison";
  const std::string scene_path = argc > 2 ? argv[2] : "scenes/orbit.toml";
  const int views = argc > 3 ? std::stoi(argv[3]) : 24;
  const int checked_every = views >= 4 ? views / 4 : 1;  // views compared by PSNR
  std::filesystem::create_directories(out);
  const SceneDescription desc = load_scene_description(scene_path);
  std::ofstream p(out / "params.txt");
  p << "scene " << desc.title << "\nmachine " << machine_description() << "\n";
  p << "views " << views << "\nchecked_every " << checked_every << "\n";
  bool wrote_volume = false;
  for (RenderMode mode : {RenderMode::isosurface, RenderMode::dvr_shaded, RenderMode::mip}) {
    SceneDescription d = desc;
    d.mode = mode;
    LoadedScene scene = load_scene(d);
    const RenderScene& r = scene.render;
    const std::vector<Camera> cams = orbit_cameras(scene, views, 640, 512);
    if (!wrote_volume) {
      wrote_volume = true;
      const GridGeometry& g = r.anatomy->geometry();
      p << "dims " << g.dims.x << " " << g.dims.y << " " << g.dims.z << "\n";
      p << "spacing " << g.spacing.x << " " << g.spacing.y << " " << g.spacing.z << "\n";
      p << "origin " << g.origin.x << " " << g.origin.y << " " << g.origin.z << "\n";
      for (int c = 0; c < 3; ++c)
        p << "direction" << c << " " << g.direction[c].x << " " << g.direction[c].y << " "
          << g.direction[c].z << "\n";
      // The voxels as the CT stores them (u16), the peers' native input.
      const std::vector<float> voxels = r.anatomy->linear();
      std::vector<uint16_t> u16(voxels.size());
      for (size_t i = 0; i < u16.size(); ++i)
        u16[i] = uint16_t(std::clamp(std::lround(voxels[i]), 0L, 65535L));
      const std::string raw = (out / "anatomy.u16").string();
      std::ofstream(raw, std::ios::binary)
          .write(reinterpret_cast<const char*>(u16.data()), std::streamsize(u16.size() * 2));
      p << "raw " << raw << "\n";
      p << "size " << cams[0].width << " " << cams[0].height << "\n";
      p << "fov_deg " << 2.0 * std::atan(cams[0].top / cams[0].focal) * 180.0 / M_PI << "\n";
      p << "background " << r.background.x << " " << r.background.y << " " << r.background.z
        << "\n";
      p << "lighting " << r.lighting.ambient << " " << r.lighting.diffuse << " "
        << r.lighting.specular << " " << r.lighting.shininess << "\n";
      for (int v = 0; v < views; ++v) {
        const Camera& c = cams[size_t(v)];
        const glm::dvec3 target = c.eye + c.forward * 100.0;
        p << "view " << c.eye.x << " " << c.eye.y << " " << c.eye.z << " " << target.x << " "
          << target.y << " " << target.z << " " << c.up.x << " " << c.up.y << " " << c.up.z << "\n";
      }
      const IsoSurface& bone = r.anatomy_surfaces.at(0);
      p << "iso " << bone.value << " " << bone.color.x << " " << bone.color.y << " " << bone.color.z
        << "\n";
      p << "mip " << r.mip_level << " " << r.mip_window << "\n";
      p << "step_mm " << r.dvr_step_mm << "\n";
      // The transfer function sampled every 5 units: both renderers interpolate the same
      // function, not the same knots (Vista interpolates extinction, VTK opacity).
      for (float x = 0.0f; x <= 2500.0f; x += 5.0f) {
        glm::vec3 col;
        float ext;
        r.transfer_function.lookup(x, &col, &ext);
        p << "tf " << x << " " << col.x << " " << col.y << " " << col.z << " " << ext << "\n";
      }
    }
    const FrameSettings every = FrameSettings::every_pixel();
    for (int threads : {1, 2}) {
      FrameRenderer renderer(threads);
      Frame frame;
      renderer.render(r, cams[0], every, frame);  // allocation
      double total = 0.0;
      for (int v = 0; v < views; ++v) {
        resolve_lights(scene, cams[size_t(v)]);
        const auto a = std::chrono::steady_clock::now();  // one frame per view, as VTK's
        renderer.render(r, cams[size_t(v)], every, frame);
        total += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
        if (threads == 2 && v % checked_every == 0)
          write_png(
              out / (std::string("vista_") + mode_key(mode) + "_" + std::to_string(v) + ".png"),
              resolve(frame.image, r.background));
      }
      p << "vista_ms_" << mode_key(mode) << "_" << threads << " " << 1e3 * total / views << "\n";
      std::printf("vista %-4s %d thread(s): %.1f ms per view\n", mode_key(mode), threads,
                  1e3 * total / views);
      std::fflush(stdout);
    }
    // The reference: 2 x 2 rays per pixel, DVR at a tenth of the step, no early termination.
    scene.render.dvr_step_mm = 0.1f;
    scene.render.opacity_cutoff = 1.0f;
    FrameRenderer two(2);
    for (int v = 0; v < views; v += checked_every) {
      resolve_lights(scene, cams[size_t(v)]);
      const ColorImage ref = supersampled(scene, cams[size_t(v)], 2, two);
      write_png(
          out / (std::string("reference_") + mode_key(mode) + "_" + std::to_string(v) + ".png"),
          resolve(ref, r.background));
    }
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
