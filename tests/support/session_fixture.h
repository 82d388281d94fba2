// A small interactive-session scene for the pipeline tests: the head phantom with no anatomy
// surfaces, one beam whose 50 % dose isosurface is drawn pure green, seen from above, its dose
// from the engine on loopback; and helpers that measure that isosurface in a frame.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/session/interactive_session.h"
#include "firmware-host/session/scene_loader.h"
#include "firmware-host/session/streamed_dose.h"
#include "io/scene_file.h"

namespace vista::test {

inline const char* kSessionTestScene = R"(
title = "session test"
legend = false
background = [0.0, 0.0, 0.0]
[anatomy]
source = "phantom"
[dose]
source = "engine"
spacing = 4.0
voxel = "f32"
relative = true
[[dose.surface]]
value = 0.5
color = [0.0, 1.0, 0.0]
opacity = 1.0
[[beam]]
name = "A"
isocentre = [-52.0, 5.0, 5.0]
gantry = 270
weight = 100
jaws = [-15, 15, -15, 15]
outline = false
[camera]
eye = [-52.0, 5.0, 605.0]
target = [-52.0, 5.0, 5.0]
up = [0.0, -1.0, 0.0]
fov_deg = 36
)";

// The stick pushed right for 1.5 s: the beam's gantry turns about 60 degrees at 40 deg/s.
inline const char* kTurnGantryScript = "0 x=0\n0.5 x=0\n0.6 x=1\n2.1 x=1\n2.2 x=0\n2.5 x=0\n";

struct SessionScene {
  SceneDescription description;
  LoadedScene scene;
  std::vector<Beam> beams;
};

inline std::unique_ptr<SessionScene> load_session_scene() {
  auto s = std::make_unique<SessionScene>();
  s->description = parse_scene(kSessionTestScene, "session_test.toml");
  s->scene = load_scene(s->description, {}, false);
  for (const auto& b : scene_beams(s->scene)) s->beams.push_back(b.beam);
  return s;
}

inline std::unique_ptr<DoseServer> start_engine(const SessionScene& s, uint16_t port = 0) {
  return start_dose_engine(
      *s.description.dose, s.scene.anatomy.get(), s.description.anatomy->hu_offset, s.beams,
      [](const std::string&) {}, port);
}

inline SessionOptions small_session(const DoseServer& engine, int width = 160, int height = 160) {
  SessionOptions o;
  o.view.width = width;
  o.view.height = height;
  o.controls = default_controls();
  o.dose_engine = net::Endpoint{"127.0.0.1", engine.port()};
  o.dose_relative = true;
  o.moving.sampling.start_spacing = 4;
  o.moving.sampling.final_spacing = 2;
  o.still.sampling.start_spacing = 4;
  o.still.sampling.final_spacing = 1;
  o.threads = 2;
  o.quiet = true;
  o.seconds = 120;  // a safety net: each test stops itself long before
  return o;
}

// The green isosurface's pixels: their count and principal axis angle (degrees, 0..180).
struct Blob {
  int pixels = 0;
  double angle_deg = 0;
};
inline Blob green_blob(const RgbImage& img) {
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.at(x, y);
      if (p[1] > 60 && p[1] > 2 * p[0] && p[1] > 2 * p[2]) {
        n += 1, sx += x, sy += y, sxx += double(x) * x, syy += double(y) * y, sxy += double(x) * y;
      }
    }
  Blob b;
  b.pixels = int(n);
  if (n < 3) return b;
  const double mx = sx / n, my = sy / n;
  const double cxx = sxx / n - mx * mx, cyy = syy / n - my * my, cxy = sxy / n - mx * my;
  b.angle_deg = std::fmod(0.5 * std::atan2(2 * cxy, cxx - cyy) * 180.0 / M_PI + 180.0, 180.0);
  return b;
}
// The smaller difference of two axis angles, 0..90.
inline double axis_difference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

}  // namespace vista::test
