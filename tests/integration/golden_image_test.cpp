// Small golden images of the built-in demo in each rendering mode, compared by PSNR.
// Regenerate only on purpose: VISTA_REGENERATE_GOLDEN=1 ctest -R Golden
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/png_file.h"
#include "io/scene_file.h"

namespace vista {
namespace {

double psnr(const RgbImage& a, const RgbImage& b) {
  double se = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = double(a.rgb[i]) - double(b.rgb[i]);
    se += d * d;
  }
  const double mse = se / double(a.rgb.size());
  return mse == 0.0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / mse);
}

void check_golden(SceneDescription desc, const std::string& name) {
  LoadedScene scene = load_scene(desc);
  const auto cams = scene_cameras(scene, 160, 128);
  resolve_lights(scene, cams[0]);
  FrameRenderer renderer(2);
  Frame frame;
  const RgbImage img = render_image(scene, renderer, cams[0], FrameSettings::every_pixel(), frame);
  const std::filesystem::path golden =
      std::filesystem::path(VISTA_SOURCE_DIR) / "tests/golden" / (name + ".png");
  if (const char* regen = std::getenv("VISTA_REGENERATE_GOLDEN"); regen && *regen == '1') {
    write_png(golden, img);
    GTEST_SKIP() << "regenerated " << golden;
  }
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing";
  const RgbImage ref = read_png(golden);
  ASSERT_EQ(ref.width, img.width);
  ASSERT_EQ(ref.height, img.height);
  const double p = psnr(img, ref);
  // Different compilers and sanitizer builds round differently; 35 dB still catches any
  // visible change.
  EXPECT_GT(p, 35.0) << name << ": PSNR " << p << " dB";
  if (p <= 35.0) write_png(std::filesystem::temp_directory_path() / (name + ".actual.png"), img);
}

SceneDescription demo() {
  return parse_scene(builtin_scene("demo"), "demo.toml");
}

TEST(Golden, DemoIsosurfaces) {
  check_golden(demo(), "demo_isosurface");
}

TEST(Golden, DemoShadedDvr) {
  SceneDescription d = demo();
  d.mode = RenderMode::dvr_shaded;
  d.cut_plane.reset();
  d.legend = false;
  d.dvr_step_mm = 1.0f;
  check_golden(d, "demo_dvr_shaded");
}

TEST(Golden, DemoMip) {
  SceneDescription d = demo();
  d.mode = RenderMode::mip;
  d.cut_plane.reset();
  d.legend = false;
  d.mip_window = 1600.f;
  d.mip_level = 1600.f;
  check_golden(d, "demo_mip");
}

}  // namespace
}  // namespace vista
