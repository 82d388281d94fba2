// A scene as its file states it: sources, styles, geometry. Nothing is loaded yet.
#pragma once

#include <array>
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/beam_geometry.h"
#include "io/raw_slices.h"
#include "render/lines.h"
#include "render/render_scene.h"

namespace vista {

struct SurfaceDescription {
  IsoSurface style;
  std::string where;  // file:line of its table, for errors found later
};

// A DICOM study: the image series (by UID, or the one its structures were drawn on), and
// what to do with uneven slice gaps. Its RT Structure Set, RT Plan and RT Dose come with it.
struct DicomSource {
  std::filesystem::path path;  // directory (searched recursively) or one file
  std::string series_uid;
  bool resample_uneven = false;
  bool structures = true, beams = true;
};

struct AnatomyDescription {
  enum class Source { phantom, raw_slices, dicom, volume_file } source = Source::phantom;
  RawSliceStack slices;               // when source == raw_slices
  std::filesystem::path volume_file;  // when source == volume_file (.mha, .mhd, .nrrd, .nhdr)
  DicomSource dicom;                  // when source == dicom
  bool centre_on_origin = true;
  // Subtracted from the anatomy's values to give Hounsfield units for the dose engine: the
  // phantom stores CT numbers (HU + 1024); DICOM is rescaled to HU already.
  double hu_offset = 0.0;
  // Trilinearly upsampled this many times finer per axis after loading (1: as loaded): the
  // benchmarks' larger volumes from the same data.
  int upsample = 1;
  std::vector<SurfaceDescription> surfaces;
  std::string where;
};

// An analytic structure shape rasterised onto the anatomy grid.
struct StructureDescription {
  StructureStyle style;
  enum class Shape { none, sphere, ellipsoid, box } shape = Shape::none;  // none: restyle only
  glm::dvec3 centre{0.0}, radii{0.0};                                     // box: half sizes
  std::string where;
};

struct DoseDescription {
  // analytic: the quick closed-form dose of the beams; dicom: the RT Dose of the anatomy's
  // DICOM study; engine: the commissioned dose engine started on loopback and streamed over
  // the NIU link; link: an already running vista-dosed at `address`.
  enum class Source { analytic, dicom, engine, link } source = Source::analytic;
  std::string address = "127.0.0.1:18944";  // link
  std::string voxel = "f32";                // link voxels: u8, u16 or f32
  std::string machine;                      // engine: machine file (default: commissioned 6 MV)
  bool heterogeneity = true, scatter = true, inverse_square = true;  // engine effects
  double wait_s = 60.0;  // for the first complete revision
  // Surface values and cut-plane contour levels as fractions of the dose maximum.
  bool relative_to_max = false;
  double spacing_mm = 3.0;
  double prescription_gy = 60.0;
  double body_threshold = 0.0;  // anatomy value above which there is tissue
  std::string unit = "Gy";
  std::vector<SurfaceDescription> surfaces;
  std::string where;
};

struct BeamDescription {
  Beam beam;
  glm::vec3 color{1.0f, 1.0f, 0.3f};
  bool outline = true;
};

struct CameraDescription {
  Camera::Projection projection = Camera::Projection::perspective;
  glm::dvec3 eye{0.0, -600.0, 0.0}, target{0.0}, up{0.0, 0.0, 1.0};
  double fov_deg = 30.0;
  double height_mm = 300.0;
  std::optional<double> ipd_mm, convergence_mm;  // stereo when ipd is given
};

struct LightDescription {
  glm::dvec3 direction{0.0, 0.0, 1.0};
  double intensity = 1.0;
  bool camera_frame = true;  // direction in camera axes (x right, y up, z forward)
};

struct CutPlaneDescription {
  Plane plane;
  CutPlaneStyle style;
  float opacity = 1.0f;
};

// A HID input device of an interactive session (`vista run`), as the scene names it.
struct InputDeviceDescription {
  // none: not used; script: a joystick script (inline text or a file) played as an Extreme 3D
  // Pro; replay: a hid-recorder file; simulated: the simulated head tracker; hidraw: a
  // /dev/hidrawN node through hidapi; libusb: BUS-PORT:CONFIG.INTERFACE through libusb.
  enum class Source { none, script, replay, simulated, hidraw, libusb } source = Source::none;
  std::string path;    // file, node or USB interface path (resolved against the scene)
  std::string script;  // inline joystick script (source = "script" without a path)
  int device = 0;      // which device of a hid-recorder file
  std::string where;
};

// What a joystick axis steers, and how fast at full deflection (units per second).
enum class SteerTarget : uint8_t {
  none,
  beam_gantry,      // degrees
  beam_collimator,  // degrees
  beam_field_x,     // mm of field width (X jaws), symmetric about their centre
  beam_field_y,     // mm of field length (Y jaws)
  beam_field,       // mm of both
  beam_iso_x,       // mm, patient LPS
  beam_iso_y,
  beam_iso_z,
  beam_weight,       // relative units (or MU)
  cut_plane_offset,  // mm along the plane's normal
  camera_yaw,        // degrees about the scene's up axis
  camera_pitch,      // degrees
  camera_zoom,       // e-folds of viewing distance (1: distance x e per second)
  dose_isovalue,     // e-folds of the dose isosurface values
  contour_scale,     // e-folds of the cut-plane contour levels
};
const char* steer_target_name(SteerTarget t);

// What a joystick button (or the matching key) does when pressed.
enum class SteerAction : uint8_t {
  none,
  next_beam,
  previous_beam,
  next_mode,   // isosurface -> dvr -> dvr_shaded -> mip -> isosurface
  reset_view,  // the scene's camera, cut plane and levels
  toggle_cut_plane,
};
const char* steer_action_name(SteerAction a);

struct AxisBinding {
  int axis = 0;  // hid::Axis order: x y z rx ry rz slider dial wheel; 9, 10: hat x, hat y
  SteerTarget target = SteerTarget::none;
  double rate = 0;  // units per second at full deflection; negative inverts
};
struct ButtonBinding {
  int button = 1;  // 1-based, as the device numbers them
  SteerAction action = SteerAction::none;
};

struct ControlsDescription {
  double dead_zone = 0.08;  // of each half-range of every joystick axis
  std::vector<AxisBinding> axes;
  std::vector<ButtonBinding> buttons;
  // What a 6-DoF controller moves: the camera (orbit and zoom) or the cut plane (offset and
  // tilt), at these rates at full deflection.
  enum class SixDof { camera, cut_plane, none } six_dof = SixDof::camera;
  double six_dof_mm_per_s = 150.0, six_dof_deg_per_s = 45.0;
  // Beam edits to the dose engine: at most this many a second, and no more than this many
  // sent and not yet in a revision, so the engine is never flooded.
  double edit_rate_hz = 10.0;
  int edits_in_flight = 2;
  std::string where;
};
// The bindings used when a scene has no [controls] table (docs/session.md).
ControlsDescription default_controls();

// How an interactive session shows the scene.
struct SessionDescription {
  InputDeviceDescription joystick, six_dof, head_tracker;
  // orbit: the scene's camera steered by the controls; screen: head-tracked perspective for a
  // fixed screen; hmd: head-tracked per-eye frusta with lens pre-distortion; video: video
  // see-through, the rendering registered over a tracked, calibrated camera's frames.
  enum class View { orbit, screen, hmd, video } view = View::orbit;
  // Video see-through (view = "video"): a PLUS sequence played as a V4L2 device with its own
  // tracked poses (source = "sequence"), or a V4L2 node whose pose comes from the camera
  // tracker's sensor (source = "v4l2").
  struct Video {
    enum class Source { none, sequence, v4l2 } source = Source::none;
    std::string path;                     // .igs.mha, or /dev/videoN
    std::string tool = "ProbeToTracker";  // sequence: the transform that tracks the camera
    int sensor = 0;                       // v4l2: the camera tracker's sensor
    std::array<double, 4> intrinsics{};   // fx, fy, cx, cy in the video's pixels
    glm::dmat4 T_sensor_camera{1.0};      // camera frame (OpenCV axes) in the tracked sensor's
    glm::dmat4 T_patient_tracker{1.0};    // tracker frame in patient space (registration)
    std::string where;
  } video;
  InputDeviceDescription camera_tracker;  // video from v4l2: the pose tracker on the camera
  enum class Stereo {
    mono,
    side_by_side,
    top_bottom,
    frame_sequential,
    anaglyph
  } stereo = Stereo::mono;
  int width = 960, height = 480;  // the whole output image (both eyes when side by side)
  double seconds = 0.0;           // 0: until the window is closed (or the input ends headless)
  double ipd_mm = 64.0;
  double prediction_ms = -1.0;  // head pose predicted this far ahead; < 0: measured
  bool partial_dose = false;    // show dose revisions slice by slice as they arrive
  // screen view: the screen in the tracker's frame (mm) and where the viewer's eyes are in
  // the scene's camera pose (the tracker point that maps onto the scene camera's eye).
  glm::dvec3 screen_lower_left{-260, -160, 0}, screen_lower_right{260, -160, 0},
      screen_upper_left{-260, 160, 0};
  glm::dvec3 nominal_eye{0, 0, 600};
  // hmd view: field-of-view half-angles (degrees: left, right, up, down) and the lens.
  std::array<double, 4> hmd_fov_deg{45, 45, 45, 45};
  std::array<double, 4> hmd_k{1.0, 0.22, 0.24, 0.0};
  double hmd_scale = 1.7;
  std::string where;
};

// Freehand 3D ultrasound reconstructed while the session runs (VISTAnet's tracked probe):
// frames and probe poses from a PLUS recording played as a V4L2 device and a tracker on one
// clock, or a live V4L2 grabber with a HID pose tracker. The PLUS configuration gives the
// ImageToProbe calibration and the VolumeReconstruction settings.
struct UltrasoundDescription {
  enum class Source { sequence, v4l2, plus } source = Source::sequence;
  std::string path;  // .igs.mha, or /dev/videoN (not for plus)
  // plus: the PlusServer's address, the IMAGE device to take (empty: any), and whether each
  // IMAGE embeds ImageToReference or the poses come from TRANSFORMs named probe_tool (and
  // reference_tool; empty when the probe's transform is already to the reference).
  std::string server;
  std::string image_device = "Image_Reference";
  bool embedded_pose = true;
  std::string config;  // PLUS device-set configuration (.xml), required
  std::string probe_tool = "ProbeToTracker", reference_tool = "ReferenceToTracker";  // sequence
  InputDeviceDescription tracker;               // v4l2: the pose tracker
  int probe_sensor = 0, reference_sensor = -1;  // its sensors (-1: the tracker is the reference)
  // The grid in the reference frame: required for v4l2, else the recording's sweep gives it.
  std::optional<glm::dvec3> origin, size_mm;
  std::optional<double> spacing_mm;              // overrides OutputSpacing
  std::string interpolation, compounding, fill;  // empty: the configuration's
  double temporal_offset_ms = 0.0;           // tracker time minus video time for the same instant
  glm::dmat4 T_patient_reference{1.0};       // the reference frame in patient space (rigid)
  double publish_hz = 20.0;                  // new volume generations per second, at most
  std::vector<SurfaceDescription> surfaces;  // isosurfaces of the echo intensity (0..255)
  // Its own DVR over the echo intensity, in any render mode (empty: none).
  std::vector<TransferPoint> transfer_points;
  std::string transfer_where;
  float transfer_step_mm = 0.5f;
  bool on_cut_plane = true;  // the echoes drawn on the cut plane
  bool outlines = true;      // the probe's image and the grid's box as lines
  std::string where;
};

struct SceneDescription {
  std::filesystem::path file;
  std::string title;
  RenderMode mode = RenderMode::isosurface;
  glm::vec3 background{0.0f};
  float opacity_cutoff = 0.98f;
  bool legend = true;
  std::optional<AnatomyDescription> anatomy;
  std::vector<StructureDescription> structures;
  std::optional<DoseDescription> dose;
  std::optional<UltrasoundDescription> ultrasound;
  std::vector<BeamDescription> beams;
  std::optional<CutPlaneDescription> cut_plane;
  std::vector<TransferPoint> transfer_points;
  std::string transfer_where;
  float dvr_step_mm = 1.0f;
  float mip_window = 2000.0f, mip_level = 1000.0f;
  CameraDescription camera;
  std::vector<LightDescription> lights;
  Lighting lighting;  // coefficients only; lights come from `lights`
  std::vector<Polygon> polygons;
  std::vector<LineSegment> lines;
  std::optional<SessionDescription> session;
  ControlsDescription controls = default_controls();
};

}  // namespace vista
