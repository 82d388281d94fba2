// Scene files: every documented field parses, and bad files fail with file, line and field.
#include "io/scene_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "core/error.h"
#include "firmware-host/session/builtin_scenes.h"

namespace vista {
namespace {

// Expects parse_scene to fail with where() at `line` and a message containing `needle`.
void expect_error(const std::string& text, int line, const std::string& needle) {
  try {
    parse_scene(text, "bad.toml");
    FAIL() << "accepted:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().rfind("bad.toml:" + std::to_string(line) + ":", 0), 0u)
        << e.what() << "\nexpected line " << line;
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SceneFile, BuiltinDemoParses) {
  const SceneDescription d = parse_scene(builtin_scene("demo"), "demo.toml");
  ASSERT_TRUE(d.anatomy);
  EXPECT_EQ(d.anatomy->surfaces.size(), 2u);
  ASSERT_TRUE(d.dose);
  EXPECT_EQ(d.dose->surfaces.size(), 2u);
  EXPECT_EQ(d.beams.size(), 3u);
  EXPECT_DOUBLE_EQ(d.beams[1].beam.gantry_deg, 270.0);
  ASSERT_TRUE(d.cut_plane);
  EXPECT_EQ(d.cut_plane->style.contour_levels.size(), 5u);
  EXPECT_TRUE(d.cut_plane->style.cut_away_viewer_side);
  EXPECT_EQ(d.lights.size(), 2u);
}

TEST(SceneFile, ParsesEveryKindOfTable) {
  const char* text = R"(
mode = "dvr_shaded"
background = [0.1, 0.2, 0.3]
[transfer_function]
points = [[0, 0, 0, 0, 0], [1000, 1, 0.5, 0.2, 0.05]]
step_mm = 0.5
[mip]
window = 100
level = 50
[camera]
projection = "orthographic"
eye = [0, -100, 0]
height_mm = 200
ipd_mm = 60
convergence_mm = 400
[[polygon]]
vertices = [[0, 0, 0], [10, 0, 0], [0, 10, 0]]
color = [1, 0, 0]
[[line]]
from = [0, 0, 0]
to = [1, 2, 3]
width_px = 2
[lighting]
ambient = 0.2
)";
  const SceneDescription d = parse_scene(text, "all.toml");
  EXPECT_EQ(d.mode, RenderMode::dvr_shaded);
  EXPECT_FLOAT_EQ(d.background.z, 0.3f);
  ASSERT_EQ(d.transfer_points.size(), 2u);
  EXPECT_FLOAT_EQ(d.transfer_points[1].extinction_per_mm, 0.05f);
  EXPECT_EQ(d.camera.projection, Camera::Projection::orthographic);
  ASSERT_TRUE(d.camera.ipd_mm);
  EXPECT_DOUBLE_EQ(*d.camera.convergence_mm, 400.0);
  ASSERT_EQ(d.polygons.size(), 1u);
  EXPECT_NEAR(std::abs(d.polygons[0].plane.normal.z), 1.0, 1e-12);
  ASSERT_EQ(d.lines.size(), 1u);
  EXPECT_DOUBLE_EQ(d.lines[0].b.z, 3.0);
  EXPECT_DOUBLE_EQ(d.lighting.ambient, 0.2);
  EXPECT_EQ(d.lights.size(), 1u);  // a default light when none is given
}

TEST(SceneFile, ErrorsNameFileLineAndField) {
  expect_error("mode = \"isosurface\"\nmodee = 3\n", 2, "'modee': unknown setting");
  expect_error("[camera]\neye = [1, 2]\n", 2, "'camera.eye': expected an array of 3 numbers");
  expect_error("[camera]\nfov_deg = \"wide\"\n", 2, "'camera.fov_deg': expected a number");
  expect_error("[camera]\nfov_deg = -5\n", 2, "must be > 0");
  expect_error("[anatomy]\nsource = \"holograph\"\n", 2, "'anatomy.source'");
  expect_error("[anatomy]\nsource = \"dicom\"\n", 1, "'anatomy.path': is required");
  expect_error("[anatomy]\nsource = \"dicom\"\npath = \"x\"\nuneven_spacing = \"guess\"\n", 4,
               "expected \"refuse\" or \"resample\"");
  expect_error("[anatomy]\nsource = \"raw_slices\"\n", 1, "'anatomy.path': is required");
  expect_error("[anatomy]\nupsample = 5\n", 2, "'anatomy.upsample': must be a whole number");
  expect_error("[anatomy]\nupsample = 1.5\n", 2, "'anatomy.upsample': expected an integer");
  expect_error("\n[anatomy]\n[[anatomy.surface]]\nopacity = 0.5\n", 3,
               "'anatomy.surface[0].value'");
  expect_error("[[anatomy.surface]]\nvalue = 1\nopacity = 1.5\n", 3, "must lie in [0, 1]");
  expect_error("[[beam]]\nisocentre = [0,0,0]\njaws = [5, -5, -5, 5]\n", 3, "x1 < x2");
  expect_error("[[beam]]\ngantry = 90\n", 1, "'beam[0].isocentre': is required");
  expect_error("[dose]\nspacing = 2\n", 1, "needs [[beam]]");
  expect_error("[cut_plane]\npoint = [0,0,0]\ncontours = [1,2,3,4,5,6,7,8]\n", 3, "at most 7");
  expect_error("[cut_plane]\npoint = [0,0,0]\nnormal = [0,0,0]\n", 3, "zero vector");
  expect_error("[[polygon]]\nvertices = [[0,0,0],[1,1,1],[2,2,2]]\n", 2, "collinear");
  expect_error("[camera]\neye = [0, 0, 0]\ntarget = [0, 0, 0]\n", 1, "must differ");
  expect_error("[camera]\neye = [0, 0, inf]\n", 2, "must be finite");
  expect_error("title = \"x\"\n[camera\n", 2, "");  // TOML syntax error, with its line
  expect_error("[transfer_function]\npoints = [[0, 1, 1, 1]]\n", 2, "5 numbers");
}

TEST(SceneFile, MissingFileNamesThePath) {
  try {
    read_scene_file("/nonexistent/scene.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/nonexistent/scene.toml");
  }
}

// A deterministic fuzz pass run by every test build: mutations of the demo scene either
// parse or fail with InputError; nothing else escapes, nothing crashes (ASan/UBSan in CI).
// The coverage-guided libFuzzer target is tests/fuzz/scene_file_fuzzer.cpp.
TEST(SceneFile, MutatedScenesFailCleanly) {
  const std::string base = builtin_scene("demo");
  std::mt19937 rng(2024);
  const std::string alphabet = "[]{}=\",.0123456789-+eEinfa \n#\\'\x01\xff";
  int parsed = 0, rejected = 0;
  for (int it = 0; it < 3000; ++it) {
    std::string s = base;
    const int edits = 1 + int(rng() % 6);
    for (int e = 0; e < edits; ++e) {
      const size_t pos = rng() % s.size();
      switch (rng() % 3) {
        case 0:
          s[pos] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          s.erase(pos, 1 + rng() % 8);
          break;
        default:
          s.insert(pos, 1, alphabet[rng() % alphabet.size()]);
          break;
      }
    }
    try {
      parse_scene(s, "fuzz.toml");
      ++parsed;
    } catch (const InputError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 100);
  EXPECT_GT(parsed, 10);
}

}  // namespace
}  // namespace vista

namespace vista {
namespace {

TEST(SceneFile, BuiltinSessionParsesWithItsDevicesAndControls) {
  const SceneDescription d = parse_scene(builtin_scene("session"), "session.toml");
  ASSERT_TRUE(d.session);
  EXPECT_EQ(d.session->view, SessionDescription::View::screen);
  EXPECT_EQ(d.session->stereo, SessionDescription::Stereo::side_by_side);
  EXPECT_EQ(d.session->head_tracker.source, InputDeviceDescription::Source::simulated);
  EXPECT_EQ(d.session->joystick.source, InputDeviceDescription::Source::script);
  EXPECT_NE(d.session->joystick.script.find("button1=1"), std::string::npos);
  // The screen's 2:1 matches the output's, so pixels stay square.
  const glm::dvec3 w = d.session->screen_lower_right - d.session->screen_lower_left;
  const glm::dvec3 h = d.session->screen_upper_left - d.session->screen_lower_left;
  EXPECT_DOUBLE_EQ(glm::length(w) / glm::length(h), double(d.session->width) / d.session->height);
  // Restated bindings replace the defaults for their axis; the others stay.
  int gantry = 0;
  for (const AxisBinding& b : d.controls.axes)
    if (b.axis == 0) {
      ++gantry;
      EXPECT_EQ(b.target, SteerTarget::beam_gantry);
      EXPECT_DOUBLE_EQ(b.rate, 40.0);
    }
  EXPECT_EQ(gantry, 1);
  EXPECT_EQ(d.controls.axes.size(), default_controls().axes.size());
}

TEST(SceneFile, ControlsWithoutDefaultsHoldOnlyWhatIsWritten) {
  const SceneDescription d = parse_scene(R"(
[controls]
defaults = false
six_dof = "cut_plane"
[[controls.axis]]
axis = "hat_y"
target = "camera.zoom"
rate = -0.5
[[controls.button]]
button = 7
action = "toggle_cut_plane"
)",
                                         "c.toml");
  ASSERT_EQ(d.controls.axes.size(), 1u);
  EXPECT_EQ(d.controls.axes[0].axis, 10);
  EXPECT_EQ(d.controls.axes[0].target, SteerTarget::camera_zoom);
  EXPECT_DOUBLE_EQ(d.controls.axes[0].rate, -0.5);
  ASSERT_EQ(d.controls.buttons.size(), 1u);
  EXPECT_EQ(d.controls.buttons[0].button, 7);
  EXPECT_EQ(d.controls.buttons[0].action, SteerAction::toggle_cut_plane);
  EXPECT_EQ(d.controls.six_dof, ControlsDescription::SixDof::cut_plane);
  EXPECT_FALSE(d.session);
}

TEST(SceneFile, SessionErrorsNameLineAndField) {
  expect_error("[session]\nstereo = \"wobble\"\n", 2, "session.stereo");
  expect_error("[session]\nview = \"hmd\"\nstereo = \"anaglyph\"\n", 3, "side by side");
  expect_error("[session]\n[session.joystick]\nsource = \"hidraw\"\n", 2, "path");
  expect_error("[session]\n[session.joystick]\nsource = \"script\"\n", 2, "script");
  expect_error(
      "[session]\n[session.screen]\nlower_left = [0, 0, 0]\nlower_right = [100, 0, 0]\n"
      "upper_left = [50, 100, 0]\n",
      2, "rectangle");
  expect_error("[session]\n[session.screen]\nnominal_eye = [0, 0, -600]\n", 2, "in front");
  expect_error("[session]\n[session.hmd]\nfov_deg = [45, 45, 45, 95]\n", 3, "half-angle");
  expect_error("[controls]\n[[controls.axis]]\naxis = \"q\"\n", 3, "expected one of");
  expect_error("[controls]\n[[controls.axis]]\ntarget = \"beam.gantry\"\n", 2, "axis");
  expect_error("[controls]\n[[controls.button]]\nbutton = 65\n", 3, "[1, 64]");
  expect_error("[controls]\nedits_in_flight = 0\n", 2, "[1, 32]");
  expect_error("[controls]\nedit_rate_hz = 0\n", 2, "> 0");
  expect_error("[session]\nview = \"video\"\n", 2, "[session.video]");
  expect_error("[session]\n[session.video]\nsource = \"v4l2\"\npath = \"/dev/video0\"\n", 2,
               "intrinsics");
  expect_error(
      "[session]\n[session.video]\nsource = \"v4l2\"\npath = \"/dev/video0\"\n"
      "intrinsics = [500, 500, 320, 240]\n"
      "T_patient_tracker = [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n",
      6, "rigid");
  expect_error(
      "[session]\nview = \"video\"\n[session.video]\nsource = \"v4l2\"\n"
      "path = \"/dev/video0\"\nintrinsics = [500, 500, 320, 240]\n",
      2, "camera_tracker");
  expect_error(
      "[session]\nview = \"video\"\nstereo = \"anaglyph\"\n[session.video]\n"
      "source = \"v4l2\"\npath = \"/dev/video0\"\nintrinsics = [500, 500, 320, 240]\n",
      2, "mono");
}

}  // namespace
}  // namespace vista

namespace vista {
namespace {

TEST(SceneFile, UltrasoundFromAPlusServer) {
  const SceneDescription d = parse_scene(R"([ultrasound]
source = "plus"
server = "10.0.0.7:18945"
pose = "transforms"
probe_tool = "ProbeToReference"
reference_tool = ""
config = "device_set.xml"
origin = [0, 0, 0]
size_mm = [40, 30, 20]
[ultrasound.transfer_function]
step_mm = 0.25
points = [[0, 0, 0, 0, 0], [255, 1, 0.5, 0.25, 0.75]]
)",
                                         "dir/us.toml");
  ASSERT_TRUE(d.ultrasound);
  const UltrasoundDescription& u = *d.ultrasound;
  EXPECT_EQ(u.source, UltrasoundDescription::Source::plus);
  EXPECT_EQ(u.server, "10.0.0.7:18945");
  EXPECT_EQ(u.image_device, "Image_Reference");  // PlusServer's name for Image to Reference
  EXPECT_FALSE(u.embedded_pose);
  EXPECT_EQ(u.probe_tool, "ProbeToReference");
  EXPECT_EQ(u.reference_tool, "");
  EXPECT_EQ(u.config, "dir/device_set.xml");
  EXPECT_TRUE(u.path.empty());
  ASSERT_EQ(u.transfer_points.size(), 2u);
  EXPECT_EQ(u.transfer_points[1].value, 255.0f);
  EXPECT_EQ(u.transfer_points[1].color, glm::vec3(1.0f, 0.5f, 0.25f));
  EXPECT_EQ(u.transfer_points[1].extinction_per_mm, 0.75f);
  EXPECT_EQ(u.transfer_step_mm, 0.25f);
  EXPECT_TRUE(d.transfer_points.empty());  // the anatomy's stays its own
}

TEST(SceneFile, UltrasoundSourceErrorsNameLineAndField) {
  const std::string grid = "origin = [0, 0, 0]\nsize_mm = [1, 1, 1]\n";
  expect_error("[ultrasound]\nsource = \"plus\"\nconfig = \"c.xml\"\n" + grid, 1,
               "'ultrasound.server'");
  expect_error(
      "[ultrasound]\nsource = \"plus\"\nserver = \"h\"\npath = \"x.mha\"\nconfig = "
      "\"c.xml\"\n" +
          grid,
      4, "takes a server, not a path");
  expect_error(
      "[ultrasound]\nsource = \"plus\"\nserver = \"h\"\npose = \"guessed\"\nconfig = "
      "\"c.xml\"\n" +
          grid,
      4, "'ultrasound.pose'");
  expect_error("[ultrasound]\nsource = \"plus\"\nserver = \"h\"\nconfig = \"c.xml\"\n", 1,
               "needs the grid");
  expect_error("[ultrasound]\npath = \"s.mha\"\nserver = \"h\"\nconfig = \"c.xml\"\n", 3,
               "only a plus source takes it");
  expect_error(
      "[ultrasound]\npath = \"s.mha\"\nconfig = \"c.xml\"\n[ultrasound.transfer_function]\n"
      "points = [[0, 1, 1]]\n",
      5, "'ultrasound.transfer_function.points'");
}

}  // namespace
}  // namespace vista
