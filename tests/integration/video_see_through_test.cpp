// Video see-through: a recorded camera (a PLUS sequence of frames with their tracked poses,
// played through the fake V4L2 device) forms the background, its pose and intrinsics drive the
// virtual camera, and a rendered marker at a known patient point lands on the pixel where the
// camera imaged that point, in every frame, as the camera moves.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/monotonic_clock.h"
#include "firmware-host/session/interactive_session.h"
#include "firmware-host/session/session_devices.h"
#include "io/plus_sequence.h"
#include "io/scene_file.h"

namespace vista {
namespace {

constexpr int kW = 64, kH = 48, kFrames = 20, kScale = 4;
constexpr double kFx = 60, kFy = 62, kCx = 30.5, kCy = 24.0;
const glm::dvec3 kMarker{10.0, 0.0, 5.0};  // patient mm

// The camera of frame k: 300 mm anterior of the marker plane, moving left to right, looking
// posterior (+y); OpenCV axes: x -> patient +x, y (down) -> patient -z, z (forward) -> +y.
glm::dmat4 camera_pose(int k) {
  glm::dmat4 T(1.0);
  T[0] = {1, 0, 0, 0};
  T[1] = {0, 0, -1, 0};
  T[2] = {0, 1, 0, 0};
  T[3] = {-20.0 + 2.0 * k, -300.0, 2.0 * std::sin(k * 0.5), 1};
  return T;
}

// Where the camera imaged the marker in frame k (OpenCV pixel coordinates).
glm::dvec2 imaged_at(int k) {
  const glm::dvec3 c = glm::dvec3(glm::inverse(camera_pose(k)) * glm::dvec4(kMarker, 1));
  return {kFx * c.x / c.z + kCx, kFy * c.y / c.z + kCy};
}

std::filesystem::path write_camera_sequence() {
  PlusSequence s;
  s.width = kW;
  s.height = kH;
  s.image_orientation = "MF";
  s.pixels.assign(size_t(kW) * kH * kFrames, 40);
  for (int k = 0; k < kFrames; ++k) {
    PlusFrame f;
    f.timestamp_s = 0.1 * k;
    PlusTransform t;
    t.matrix = camera_pose(k);
    t.valid = true;
    f.transforms["CameraToTracker"] = t;
    s.frames.push_back(f);
    const glm::dvec2 p = imaged_at(k);
    const int u = int(std::lround(p.x)), v = int(std::lround(p.y));
    s.pixels[size_t(k) * kW * kH + size_t(v) * kW + size_t(u)] = 255;
  }
  const auto path = std::filesystem::temp_directory_path() / "vista_camera.igs.mha";
  write_plus_sequence(path, s);
  return path;
}

TEST(VideoSeeThrough, RenderedMarkerLandsWhereTheCameraImagedIt) {
  const auto path = write_camera_sequence();
  // A red square 6 mm across at the marker, facing the camera; nothing else in the scene.
  const std::string scene_text = R"(
title = "see-through"
legend = false
[[polygon]]
vertices = [[7.0, 0.0, 2.0], [13.0, 0.0, 2.0], [13.0, 0.0, 8.0], [7.0, 0.0, 8.0]]
color = [1.0, 0.0, 0.0]
[camera]
eye = [0.0, -300.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
[session]
view = "video"
width = 256
height = 192
[session.video]
source = "sequence"
path = ")" + path.string() + R"("
tool = "CameraToTracker"
intrinsics = [60.0, 62.0, 30.5, 24.0]
)";
  const SceneDescription desc = parse_scene(scene_text, "see_through.toml");
  LoadedScene scene = load_scene(desc);
  SessionOptions o;
  o.view = *desc.session;
  o.controls = desc.controls;
  o.quiet = true;
  o.seconds = 3;
  o.threads = 2;
  o.still.sampling.start_spacing = o.still.sampling.final_spacing = 1;
  o.moving = o.still;
  const int64_t start = monotonic_ns();
  int tracked = 0, checked = 0;
  double worst = 0;
  int background_off = 0;
  o.on_frame = [&](const SessionFrame& f, const RgbImage& img) {
    if (!f.camera_tracked || f.repeated) return;
    ++tracked;
    const int k = int(std::lround(double(f.video_frame_ns - start) / 1e8));
    if (k < 0 || k >= kFrames) return;
    double n = 0, sx = 0, sy = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const uint8_t* p = img.at(x, y);
        if (p[0] > 200 && p[1] < 80 && p[2] < 80) n += 1, sx += x + 0.5, sy += y + 0.5;
      }
    if (n < 4) return;
    // The marker imaged at OpenCV pixel p covers output pixels around (p + 0.5) * scale.
    const glm::dvec2 want = (imaged_at(k) + 0.5) * double(kScale);
    worst = std::max(worst, glm::length(glm::dvec2(sx / n, sy / n) - want));
    ++checked;
    // Away from the marker the background is the video's grey 40 (studio-range exact).
    const uint8_t* corner = img.at(2, 2);
    if (std::abs(int(corner[0]) - 40) > 1 || corner[0] != corner[1]) {
      if (background_off++ == 0)
        ADD_FAILURE() << "corner " << int(corner[0]) << " " << int(corner[1]) << " "
                      << int(corner[2]);
    }
  };
  InteractiveSession session(scene, o, session_devices(o.view, start));
  const SessionSummary sum = session.run();
  std::filesystem::remove(path);
  EXPECT_GE(tracked, 5) << "too few frames with a tracked camera";
  EXPECT_GE(checked, 5);
  EXPECT_LT(worst, 1.5) << "rendering and video disagree by " << worst << " output pixels";
  EXPECT_EQ(background_off, 0) << "the background is not the video";
  EXPECT_GT(sum.frames, 5u);
}

}  // namespace
}  // namespace vista
