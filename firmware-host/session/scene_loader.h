// Turns a scene description into loaded volumes and the RenderScene that points into them.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/dicom/dicom_study.h"
#include "io/scene_description.h"
#include "render/camera.h"
#include "render/frame_renderer.h"
#include "render/image.h"
#include "render/lines.h"
#include "render/render_scene.h"

namespace vista {

struct LoadedScene {
  SceneDescription description;
  std::unique_ptr<RenderVolume> anatomy;
  std::unique_ptr<NormalVolume> normals;
  std::unique_ptr<LabelVolume> labels;
  std::unique_ptr<LabelBricks> label_bricks;
  std::unique_ptr<RenderVolume> dose;
  std::string dose_unit;              // as the dose states it ("Gy", "(relative)")
  std::string dose_link_summary;      // what crossed the NIU link, for an engine or link dose
  std::unique_ptr<DicomStudy> study;  // when the anatomy comes from DICOM
  RenderScene render;
  std::vector<LineSegment> lines;  // beam outlines and annotations
};

using Progress = std::function<void(const std::string&)>;

// A built-in scene by name ("demo") or a scene file by path; InputError on bad text.
SceneDescription load_scene_description(const std::string& name_or_path);

// Loads everything the description names. Throws InputError naming the file, line and field
// of whatever is wrong; nothing is returned from a half-loaded scene.
// With fetch_streamed_dose false, an engine or link dose is left for the caller to stream
// (an interactive session keeps the link open): the scene then has no dose yet, and its dose
// surfaces and contour levels keep the file's values (fractions when relative).
LoadedScene load_scene(const SceneDescription& description, const Progress& progress = {},
                       bool fetch_streamed_dose = true);
// The beams a scene shows: its [[beam]]s, then its DICOM plan's.
std::vector<BeamDescription> scene_beams(const LoadedScene& scene, const Progress& progress = {});

// The scene's camera (or its left and right eyes) for an image of width x height pixels,
// with camera-frame lights resolved into patient space.
std::vector<Camera> scene_cameras(const LoadedScene& scene, int width, int height);
void resolve_lights(LoadedScene& scene, const Camera& camera);
// The same into any lighting (an interactive session's own scene); allocates nothing once
// `out` holds as many lights.
void resolve_lights(const std::vector<LightDescription>& lights, const Camera& camera,
                    Lighting& out);

// Ray casting (or refining the previous frame of the same view), resampling, then lines at
// full resolution, then the legend: one finished image per camera.
const RgbImage& render_image(LoadedScene& scene, FrameRenderer& renderer, const Camera& camera,
                             const FrameSettings& settings, Frame& frame,
                             bool refine_previous = false);

}  // namespace vista
