// A scene as its file states it: sources, styles, geometry. Nothing is loaded yet.
#pragma once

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
};

}  // namespace vista
