// Turns a scene description into loaded volumes and the RenderScene that points into them.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "firmware-host/recon/ultrasound_setup.h"
#include "io/dicom/dicom_study.h"
#include "io/scene_description.h"
#include "render/camera.h"
#include "render/frame_renderer.h"
#include "render/lines.h"
#include "render/render_scene.h"

namespace vista {

struct LoadedScene {
  SceneDescription description;
  std::unique_ptr<RenderVolume> anatomy;
  std::unique_ptr<NormalVolume> normals;
  std::unique_ptr<CellMasks> anatomy_masks;               // for the anatomy surfaces as loaded
  std::unique_ptr<TransferMasks> anatomy_transfer_masks;  // for the transfer function as loaded
  std::unique_ptr<MipColumns> anatomy_mip_columns;        // a 16-bit anatomy shown as MIP
  std::unique_ptr<LabelVolume> labels;
  std::unique_ptr<LabelBricks> label_bricks;
  std::unique_ptr<RenderVolume> dose;
  std::string dose_unit;              // as the dose states it ("Gy", "(relative)")
  std::string dose_link_summary;      // what crossed the NIU link, for an engine or link dose
  std::unique_ptr<DicomStudy> study;  // when the anatomy comes from DICOM
  // [ultrasound]: its recording, calibration and grid; the whole sweep reconstructed when the
  // scene was loaded for a still picture (a session reconstructs it live instead).
  std::shared_ptr<const UltrasoundSetup> ultrasound;
  std::unique_ptr<RenderVolume> ultrasound_volume;
  RenderScene render;
  std::vector<LineSegment> lines;  // beam outlines and annotations
};

using Progress = std::function<void(const std::string&)>;

// The ultrasound grid's box and the probe's image outline, as drawn.
inline constexpr glm::vec3 kUltrasoundBoxColor{0.45f, 0.8f, 1.0f};
inline constexpr glm::vec3 kUltrasoundProbeColor{1.0f, 0.55f, 0.2f};

// A built-in scene by name ("demo") or a scene file by path; InputError on bad text.
SceneDescription load_scene_description(const std::string& name_or_path);

// Loads everything the description names. Throws InputError naming the file, line and field
// of whatever is wrong; nothing is returned from a half-loaded scene.
// With fetch_streamed_dose false, an engine or link dose is left for the caller to stream
// (an interactive session keeps the link open): the scene then has no dose yet, and its dose
// surfaces and contour levels keep the file's values (fractions when relative).
// With reconstruct_ultrasound false, a recorded sweep is prepared (grid, calibration) but not
// reconstructed: an interactive session pastes it live.
LoadedScene load_scene(const SceneDescription& description, const Progress& progress = {},
                       bool fetch_streamed_dose = true, bool reconstruct_ultrasound = true);
// The beams a scene shows: its [[beam]]s, then its DICOM plan's.
std::vector<BeamDescription> scene_beams(const LoadedScene& scene, const Progress& progress = {});

// The scene's camera (or its left and right eyes) for an image of width x height pixels,
// with camera-frame lights resolved into patient space.
std::vector<Camera> scene_cameras(const LoadedScene& scene, int width, int height);
// `views` views orbiting the scene camera's target: the scene's (first) camera turned about
// the axis through the target along its up by 360 / views degrees each, the benchmarks' orbit.
std::vector<Camera> orbit_cameras(const LoadedScene& scene, int views, int width, int height);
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
