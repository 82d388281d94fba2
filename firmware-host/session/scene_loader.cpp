// Scene assembly: loads or synthesises volumes, rasterises structures, derives cut plane,
// beam outlines and cameras.
#include "firmware-host/session/scene_loader.h"

#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/dicom_scene.h"
#include "io/scene_file.h"

#include <cmath>

#include "core/error.h"
#include "firmware-host/session/streamed_dose.h"
#include "io/raw_slices.h"
#include "io/volume_file.h"
#include "render/beam_outline.h"
#include "render/legend.h"
#include "render/volume_upsampling.h"
#include "sim/dose/analytic_beam_dose.h"
#include "sim/phantom/head_phantom.h"

namespace vista {
namespace {

bool inside_shape(const StructureDescription& s, const glm::dvec3& p) {
  const glm::dvec3 q = (p - s.centre) / s.radii;
  if (s.shape == StructureDescription::Shape::box)
    return std::abs(q.x) <= 1.0 && std::abs(q.y) <= 1.0 && std::abs(q.z) <= 1.0;
  return glm::dot(q, q) <= 1.0;
}

void rasterise(const StructureDescription& s, int bit, LabelVolume& labels) {
  const GridGeometry& g = labels.geometry;
  size_t n = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i, ++n)
        if (inside_shape(s, g.patient_from_index({i, j, k}))) labels.bits[n] |= 1u << bit;
}

}  // namespace

std::vector<BeamDescription> scene_beams(const LoadedScene& scene, const Progress& progress) {
  std::vector<BeamDescription> all = scene.description.beams;
  if (scene.study && scene.description.anatomy->dicom.beams) {
    const auto from_plan = dicom_beams(
        *scene.study, progress ? progress : [](const std::string&) {});
    all.insert(all.end(), from_plan.begin(), from_plan.end());
  }
  return all;
}

LoadedScene load_scene(const SceneDescription& d, const Progress& progress,
                       bool fetch_streamed_dose, bool reconstruct) {
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  LoadedScene out;
  out.description = d;
  RenderScene& rs = out.render;
  rs.mode = d.mode;
  rs.background = d.background;
  rs.opacity_cutoff = d.opacity_cutoff;
  rs.dvr_step_mm = d.dvr_step_mm;
  rs.mip_window = d.mip_window;
  rs.mip_level = d.mip_level;
  rs.lighting = d.lighting;
  if (!d.transfer_points.empty())
    rs.transfer_function = TransferFunction(d.transfer_points, d.transfer_where);

  if (d.anatomy) {
    const AnatomyDescription& a = *d.anatomy;
    ScalarVolume ct;
    if (a.source == AnatomyDescription::Source::phantom) {
      say("anatomy: synthesising the head phantom");
      Phantom ph = make_head_phantom();
      ct = std::move(ph.ct);
      out.labels = std::make_unique<LabelVolume>(std::move(ph.labels));
      rs.structures = ph.structures;
    } else if (a.source == AnatomyDescription::Source::volume_file) {
      say("anatomy: reading " + a.volume_file.string());
      try {
        ct = read_volume_file(a.volume_file);
      } catch (const InputError& e) {
        throw InputError(a.where, e.what());
      }
    } else if (a.source == AnatomyDescription::Source::dicom) {
      say("anatomy: scanning " + a.dicom.path.string());
      StudyOptions options;
      options.series_uid = a.dicom.series_uid;
      options.uneven = a.dicom.resample_uneven ? UnevenSpacing::resample : UnevenSpacing::refuse;
      try {
        out.study = std::make_unique<DicomStudy>(scan_dicom(a.dicom.path, options, say));
      } catch (const InputError& e) {
        throw InputError(a.where, e.what());
      }
      const ImageSeries* series = out.study->primary_series();
      if (!series) throw InputError(a.where, a.dicom.path.string() + " holds no image series");
      if (series->slices.size() < 2)
        throw InputError(a.where, "the image series has one slice; a volume needs two or more");
      for (const std::string& m : out.study->problems) say("dicom: " + m);
      for (const std::string& m : out.study->notes) say("dicom: " + m);
      for (const std::string& m : series->notes) say("dicom: " + m);
      for (const std::string& m : out.study->skipped) say("dicom: skipped " + m);
      say("anatomy: reading " + std::to_string(series->slices.size()) + " " + series->modality +
          " slices");
      ct = load_series_voxels(*series);
      if (a.dicom.structures) {
        out.labels = std::make_unique<LabelVolume>();
        out.labels->geometry = ct.geometry;
        out.labels->bits.assign(size_t(ct.geometry.voxel_count()), 0u);
        add_dicom_structures(*out.study, *out.labels, rs.structures, say);
      }
    } else {
      say("anatomy: reading " + std::to_string(a.slices.count) + " slices from " +
          a.slices.directory.string());
      ct = read_raw_slices(a.slices);
      if (a.centre_on_origin) {
        ct.geometry.origin = glm::dvec3(0.0);
        ct.geometry.origin =
            -ct.geometry.patient_from_index(0.5 * glm::dvec3(ct.geometry.dims - 1));
      }
    }
    ct.validate(a.where);
    if (a.upsample > 1) {
      if (out.labels) throw InputError(a.where, "upsample is for anatomy without structures");
      say("anatomy: upsampling " + std::to_string(a.upsample) + " times per axis");
      ct = upsample_volume(ct, a.upsample);
    }
    out.anatomy = std::make_unique<RenderVolume>(ct);
    // The bricked copy holds every voxel: the input goes before the normals come, so the two
    // are never held with them at once (the load's peak memory).
    ct = ScalarVolume();
    say("anatomy: precomputing quantised normals for " +
        std::to_string(out.anatomy->geometry().voxel_count()) + " voxels");
    out.normals = std::make_unique<NormalVolume>(NormalVolume::compute(*out.anatomy));
    for (const auto& s : a.surfaces) rs.anatomy_surfaces.push_back(s.style);
  }

  // Structures: restyle the phantom's, or rasterise analytic shapes onto the anatomy grid.
  for (const StructureDescription& s : d.structures) {
    if (!out.anatomy) throw InputError(s.where, "structures need an [anatomy] grid");
    int bit = -1;
    for (size_t k = 0; k < rs.structures.size(); ++k)
      if (rs.structures[k].name == s.style.name) bit = int(k);
    if (bit < 0) {
      if (s.shape == StructureDescription::Shape::none)
        throw InputError(s.where, "structure '" + s.style.name + "' has no shape and is not one " +
                                      "the anatomy provides");
      if (rs.structures.size() >= size_t(kMaxStructures))
        throw InputError(s.where, "at most 32 structures are supported");
      bit = int(rs.structures.size());
      rs.structures.push_back(s.style);
    } else {
      rs.structures[bit] = s.style;
    }
    if (s.shape != StructureDescription::Shape::none) {
      if (!out.labels) {
        out.labels = std::make_unique<LabelVolume>();
        out.labels->geometry = out.anatomy->geometry();
        out.labels->bits.assign(size_t(out.anatomy->geometry().voxel_count()), 0u);
      }
      say("structures: rasterising " + s.style.name);
      rasterise(s, bit, *out.labels);
    }
  }

  const std::vector<BeamDescription> all_beams = scene_beams(out, say);
  std::vector<Beam> beams;
  for (const auto& b : all_beams) beams.push_back(b.beam);
  float dose_scale = 1.0f;  // what relative levels are fractions of
  if (d.dose && d.dose->source == DoseDescription::Source::dicom) {
    if (!out.study)
      throw InputError(d.dose->where, "a DICOM dose needs an [anatomy] with source = \"dicom\"");
    ScalarVolume dose = dicom_dose(*out.study, d.anatomy->dicom.resample_uneven, &out.dose_unit,
                                   d.dose->where, say);
    dose.validate(d.dose->where);
    out.dose = std::make_unique<RenderVolume>(dose);
    for (const auto& s : d.dose->surfaces) rs.dose_surfaces.push_back(s.style);
  } else if (d.dose && (d.dose->source == DoseDescription::Source::engine ||
                        d.dose->source == DoseDescription::Source::link)) {
    if (!fetch_streamed_dose) {
      for (const auto& s : d.dose->surfaces) rs.dose_surfaces.push_back(s.style);
    } else {
      std::string summary;
      out.dose = streamed_dose(*d.dose, out.anatomy.get(), d.anatomy ? d.anatomy->hu_offset : 0.0,
                               beams, say, &summary);
      say(summary);
      out.dose_link_summary = summary;
      for (const auto& s : d.dose->surfaces) rs.dose_surfaces.push_back(s.style);
    }
  } else if (d.dose) {
    if (!out.anatomy) throw InputError(d.dose->where, "analytic dose needs an [anatomy] grid");
    say("dose: computing the analytic dose of " + std::to_string(beams.size()) + " beams at " +
        std::to_string(d.dose->spacing_mm) + " mm");
    try {
      ScalarVolume dose = analytic_beam_dose(beams, *out.anatomy, d.dose->body_threshold,
                                             d.dose->spacing_mm, d.dose->prescription_gy);
      out.dose = std::make_unique<RenderVolume>(dose);
    } catch (const InputError& e) {
      throw InputError(d.dose->where, e.message());
    }
    for (const auto& s : d.dose->surfaces) rs.dose_surfaces.push_back(s.style);
  }
  if (d.dose && out.dose) {
    if (out.dose_unit.empty()) out.dose_unit = d.dose->unit;
    if (d.dose->relative_to_max) {
      dose_scale = out.dose->max_value();
      if (!(dose_scale > 0.0f)) throw InputError(d.dose->where, "the dose is zero everywhere");
      for (IsoSurface& s : rs.dose_surfaces) s.value *= dose_scale;
    }
  }
  if (out.anatomy) {
    rs.anatomy = out.anatomy.get();
    rs.anatomy_normals = out.normals.get();
    if (!rs.anatomy_surfaces.empty()) {
      std::vector<float> isovalues;
      for (const IsoSurface& s : rs.anatomy_surfaces) isovalues.push_back(s.value);
      out.anatomy_masks = std::make_unique<CellMasks>(CellMasks::build(*out.anatomy, isovalues));
      rs.anatomy_masks = out.anatomy_masks.get();
    }
    if (!rs.transfer_function.empty()) {
      out.anatomy_transfer_masks =
          std::make_unique<TransferMasks>(TransferMasks::build(*out.anatomy, rs.transfer_function));
      rs.anatomy_transfer_masks = out.anatomy_transfer_masks.get();
    }
    if (rs.mode == RenderMode::mip && out.anatomy->holds_u16()) {
      out.anatomy_mip_columns = std::make_unique<MipColumns>(MipColumns::build(*out.anatomy));
      rs.anatomy_mip_columns = out.anatomy_mip_columns.get();
    }
  }
  rs.labels = out.labels.get();
  if (out.labels) {
    out.label_bricks = std::make_unique<LabelBricks>(
        LabelBricks::build(out.labels->bits.data(), out.labels->geometry.dims));
    rs.label_bricks = out.label_bricks.get();
  }
  rs.dose = out.dose.get();
  if (d.ultrasound) {
    const UltrasoundDescription& u = *d.ultrasound;
    say("ultrasound: " + u.path + " with " + u.config);
    out.ultrasound = std::make_shared<const UltrasoundSetup>(prepare_ultrasound(u));
    const GridGeometry& g = out.ultrasound->grid;
    say("ultrasound: grid " + std::to_string(g.dims.x) + " x " + std::to_string(g.dims.y) + " x " +
        std::to_string(g.dims.z) + " at " + std::to_string(g.spacing.x) + " mm");
    if (reconstruct && out.ultrasound->sequence) {
      say("ultrasound: reconstructing " + std::to_string(out.ultrasound->sequence->frames.size()) +
          " frames");
      out.ultrasound_volume = reconstruct_ultrasound(*out.ultrasound);
      rs.ultrasound = out.ultrasound_volume.get();
    }
    for (const auto& s : u.surfaces) rs.ultrasound_surfaces.push_back(s.style);
    if (!u.transfer_points.empty())
      rs.ultrasound_transfer = TransferFunction(u.transfer_points, u.transfer_where);
    rs.ultrasound_step_mm = u.transfer_step_mm;
    rs.cut_plane.show_ultrasound = u.on_cut_plane;
  }

  rs.polygons = d.polygons;
  if (d.cut_plane) {
    GridGeometry grid;
    if (out.anatomy)
      grid = out.anatomy->geometry();
    else if (out.dose)
      grid = out.dose->geometry();
    else if (out.ultrasound)
      grid = out.ultrasound->patient_grid();
    else
      throw InputError(d.file.string(), "a cut plane needs an anatomy, dose or ultrasound grid");
    Polygon p;
    p.vertices = clip_plane_to_box(d.cut_plane->plane, grid.T_patient_index(), grid.dims);
    if (!p.vertices.empty()) {
      p.is_cut_plane = true;
      p.opacity = d.cut_plane->opacity;
      p.color = glm::vec3(0.5f);
      p.finalize("cut_plane");
      const bool show_us = rs.cut_plane.show_ultrasound;
      rs.cut_plane = d.cut_plane->style;
      rs.cut_plane.show_ultrasound = show_us;
      for (float& level : rs.cut_plane.contour_levels) level *= dose_scale;
      rs.cut_plane.polygon_index = int(rs.polygons.size());
      rs.polygons.push_back(std::move(p));
    } else {
      say("cut plane: misses the volume; not drawn");
    }
  }
  for (const auto& b : all_beams)
    if (b.outline) {
      auto seg = beam_outline(b.beam, b.beam.sad_mm + 150.0, b.color, 1.5f);
      out.lines.insert(out.lines.end(), seg.begin(), seg.end());
    }
  out.lines.insert(out.lines.end(), d.lines.begin(), d.lines.end());
  if (out.ultrasound && d.ultrasound->outlines) {
    std::array<LineSegment, 12> box;
    grid_box_outline(out.ultrasound->patient_grid(), kUltrasoundBoxColor, 1.0f, box);
    out.lines.insert(out.lines.end(), box.begin(), box.end());
  }
  validate_render_scene(rs);
  return out;
}

std::vector<Camera> scene_cameras(const LoadedScene& scene, int width, int height) {
  const CameraDescription& c = scene.description.camera;
  Camera centre = c.projection == Camera::Projection::perspective
                      ? perspective_camera(c.eye, c.target, c.up, c.fov_deg, width, height)
                      : orthographic_camera(c.eye, c.target, c.up, c.height_mm, width, height);
  if (!c.ipd_mm) return {centre};
  auto eyes = stereo_pair(centre, *c.ipd_mm, *c.convergence_mm);
  return {eyes[0], eyes[1]};
}

std::vector<Camera> orbit_cameras(const LoadedScene& scene, int views, int width, int height) {
  const Camera first = scene_cameras(scene, width, height)[0];
  const CameraDescription& c = scene.description.camera;
  std::vector<Camera> out;
  for (int v = 0; v < views; ++v)
    out.push_back(rotated_about(first, c.target, glm::normalize(c.up), 2.0 * M_PI * v / views));
  return out;
}

SceneDescription load_scene_description(const std::string& name_or_path) {
  if (const char* text = builtin_scene(name_or_path))
    return parse_scene(text, "builtin:" + name_or_path);
  const std::filesystem::path p(name_or_path);
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec) || p.extension() == ".dcm") {
    // A DICOM study with no scene file: the default look, from the study's own contents.
    StudyOptions options;
    options.uneven = UnevenSpacing::resample;
    return parse_scene(default_dicom_scene_text(scan_dicom(p, options), p), "dicom:" + p.string());
  }
  return read_scene_file(name_or_path);
}

void resolve_lights(const std::vector<LightDescription>& lights, const Camera& cam, Lighting& out) {
  out.lights.clear();
  for (const auto& l : lights) {
    const glm::dvec3 d = l.camera_frame ? cam.right * l.direction.x + cam.up * l.direction.y +
                                              cam.forward * l.direction.z
                                        : l.direction;
    out.lights.push_back({glm::normalize(d), l.intensity});
  }
}

void resolve_lights(LoadedScene& scene, const Camera& cam) {
  resolve_lights(scene.description.lights, cam, scene.render.lighting);
}

const RgbImage& render_image(LoadedScene& scene, FrameRenderer& renderer, const Camera& camera,
                             const FrameSettings& settings, Frame& frame, bool refine_previous) {
  if (refine_previous)
    renderer.refine(scene.render, camera, settings, frame);
  else
    renderer.render(scene.render, camera, settings, frame);
  draw_lines(scene.lines, camera, frame.lattice, frame.spacing, frame.image, frame.line_depth,
             renderer.pool());
  renderer.resolve(frame, scene.render.background, frame.display);
  RgbImage& img = frame.display;
  if (scene.description.legend) {
    const std::string unit = scene.dose_unit.empty() ? "Gy" : scene.dose_unit;
    Legend legend;
    legend_entries(scene.render, unit, &legend);
    draw_legend(img, legend, camera.height >= 400 ? 2 : 1);
  }
  return img;
}

}  // namespace vista
