// Frames placed through the transform graph (or tracker poses interpolated at a temporal
// offset), then pasted slab-parallel into one grid.
#include "firmware-host/recon/sequence_reconstruction.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <thread>

#include "core/error.h"
#include "core/rt/pose_history.h"
#include "recon/calibration_chain.h"
#include "recon/output_extent.h"
#include "recon/transform_graph.h"

namespace vista {
namespace {

const PlusVolumeReconstruction& reconstruction_of(const PlusConfig& c) {
  if (!c.reconstruction)
    throw InputError("PLUS configuration", "has no VolumeReconstruction element");
  return *c.reconstruction;
}

// Each tracked tool's poses as a history, so a frame's pose can be taken at any instant.
struct ToolHistories {
  std::map<std::string, std::unique_ptr<rt::PoseHistory>> tools;
  ToolHistories(const PlusSequence& s, double max_gap_s) {
    rt::PoseHistory::Limits limits;
    limits.max_gap_ns = int64_t(max_gap_s * 1e9);
    for (const PlusFrame& f : s.frames)
      for (const auto& [name, t] : f.transforms) {
        auto& h = tools[name];
        if (!h) h = std::make_unique<rt::PoseHistory>(s.frames.size() + 1, limits);
        TimedPose p;
        p.t_ns = int64_t(std::llround(f.timestamp_s * 1e9));
        p.valid = t.valid && recon::rigid_pose_from_matrix(t.matrix, &p.pose);
        h->push(p);  // duplicate timestamps are refused and counted; the first one stands
      }
  }
};

}  // namespace

recon::Interpolation parse_interpolation(std::string_view s, const std::string& where) {
  if (s == "LINEAR" || s == "linear") return recon::Interpolation::linear;
  if (s == "NEAREST_NEIGHBOR" || s == "nearest") return recon::Interpolation::nearest;
  throw InputError(where, "'" + std::string(s) + "' is not nearest or linear");
}

recon::HoleKernel parse_hole_kernel(std::string_view s, const std::string& where) {
  using K = recon::HoleKernel;
  for (K k : {K::nearest, K::gaussian, K::gaussian_accumulation, K::inverse_distance, K::stick})
    if (s == recon::hole_kernel_name(k)) return k;
  if (s == "NEAREST_NEIGHBOR") return K::nearest;
  if (s == "GAUSSIAN") return K::gaussian;
  if (s == "GAUSSIAN_ACCUMULATION") return K::gaussian_accumulation;
  if (s == "DISTANCE_WEIGHT_INVERSE") return K::inverse_distance;
  if (s == "STICK") return K::stick;
  throw InputError(where, "'" + std::string(s) +
                              "' is not nearest, gaussian, gaussian_accumulation, "
                              "inverse_distance or stick");
}

std::vector<recon::HoleFillingStep> hole_filling_steps(const PlusVolumeReconstruction& v) {
  std::vector<recon::HoleFillingStep> steps;
  if (!v.fill_holes) return steps;
  for (const PlusHoleFillingElement& e : v.hole_filling) {
    recon::HoleFillingStep s;
    s.kernel = parse_hole_kernel(e.type, "HoleFillingElement Type");
    s.size = e.size;
    s.stdev = e.stdev;
    s.min_known_ratio = e.minimum_known_ratio;
    s.stick_length = e.stick_length_limit;
    s.sticks = e.sticks_to_use;
    steps.push_back(s);
  }
  return steps;
}

recon::Compounding parse_compounding(std::string_view s, const std::string& where) {
  if (s == "MEAN" || s == "mean") return recon::Compounding::mean;
  if (s == "MAXIMUM" || s == "maximum") return recon::Compounding::maximum;
  if (s == "LATEST" || s == "latest") return recon::Compounding::latest;
  throw InputError(where, "'" + std::string(s) + "' is not mean, maximum or latest");
}

recon::FanSector fan_sector(const PlusVolumeReconstruction& v) {
  recon::FanSector fan;
  fan.enabled = v.fan;
  fan.angles_deg = v.fan_angles_deg;
  fan.origin_px = v.fan_origin_px;
  fan.radius_start_px = v.fan_radius_start_px;
  fan.radius_stop_px = v.fan_radius_stop_px;
  return fan;
}

recon::FrameMask frame_mask(const PlusSequence& s, const PlusVolumeReconstruction& v) {
  return recon::FrameMask(s.width, s.height, {v.clip_origin, v.clip_size}, fan_sector(v));
}

std::vector<PlacedFrame> place_frames(const PlusSequence& s, const PlusConfig& c,
                                      const SequenceReconstructionOptions& o) {
  const PlusVolumeReconstruction& v = reconstruction_of(c);
  const glm::dmat4 flip = recon::mf_from_stored(s.image_orientation, s.width, s.height);
  recon::TransformGraph fixed;
  for (const PlusTransformDefinition& t : c.transforms) fixed.set(t.from, t.to, t.matrix);
  std::optional<ToolHistories> histories;
  if (o.temporal_offset_s != 0.0) histories.emplace(s, o.max_gap_s);
  std::vector<PlacedFrame> out(s.frames.size());
  bool connected = false;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    const PlusFrame& f = s.frames[k];
    PlacedFrame& p = out[k];
    p.index = k;
    recon::TransformGraph g = fixed;
    bool in_gap = false;
    for (const auto& [name, t] : f.transforms) {
      const std::string from = name.substr(0, name.find("To"));
      const std::string to =
          name.find("To") == std::string::npos ? "" : name.substr(name.find("To") + 2);
      if (from.empty() || to.empty()) continue;
      if (!histories) {
        g.set(from, to, t.matrix, t.valid);
        continue;
      }
      Pose pose;
      const int64_t at = int64_t(std::llround((f.timestamp_s + o.temporal_offset_s) * 1e9));
      const rt::PoseLookup r = histories->tools.at(name)->at(at, &pose);
      in_gap = in_gap || r == rt::PoseLookup::gap;
      g.set(from, to, matrix_from_pose(pose), r == rt::PoseLookup::ok);
    }
    glm::dmat4 m;
    bool valid = false;
    if (!g.resolve(v.image_frame, v.reference_frame, &m, &valid)) continue;
    connected = true;
    p.T_reference_pixel = m * flip;
    p.placement = !f.image_valid ? Placement::image_invalid
                  : in_gap       ? Placement::tracker_gap
                  : !valid       ? Placement::invalid_transform
                  : o.leave_out_every > 0 && (k + 1) % o.leave_out_every == 0 ? Placement::left_out
                                                                              : Placement::placed;
  }
  if (!connected && !s.frames.empty())
    throw InputError("PLUS configuration",
                     "no frame connects " + v.image_frame + " to " + v.reference_frame +
                         " through the configuration's and the recording's transforms");
  return out;
}

ScalarVolume SequenceReconstruction::volume_f32() const {
  ScalarVolume v;
  v.geometry = grid;
  v.voxels = values;
  return v;
}

ScalarVolume SequenceReconstruction::volume_u8() const {
  ScalarVolume v;
  v.geometry = grid;
  std::vector<uint8_t> u(values.size());
  for (size_t i = 0; i < values.size(); ++i)
    u[i] = uint8_t(std::clamp(std::lround(values[i]), 0l, 255l));
  v.voxels = std::move(u);
  return v;
}

recon::LagEstimate estimate_sequence_lag(const PlusSequence& s, const PlusVolumeReconstruction& v,
                                         const std::string& tool, double max_lag_s) {
  const recon::FrameMask mask = frame_mask(s, v);
  std::vector<recon::TimedValue> video;
  std::vector<TimedPose> poses;
  for (size_t k = 0; k < s.frames.size(); ++k) {
    const PlusFrame& f = s.frames[k];
    if (f.image_valid)
      if (const auto d = recon::reflector_depth(s.frame_pixels(k).data(), size_t(s.width), mask))
        video.push_back({f.timestamp_s, *d});
    const auto t = f.transforms.find(tool);
    if (t == f.transforms.end()) continue;
    TimedPose p;
    p.t_ns = int64_t(std::llround(f.timestamp_s * 1e9));
    p.valid = t->second.valid && recon::rigid_pose_from_matrix(t->second.matrix, &p.pose);
    poses.push_back(p);
  }
  return recon::estimate_lag(video, recon::principal_motion(poses), max_lag_s);
}

recon::PasteCounts paste_frame(recon::ReconstructionVolume& volume, const uint8_t* pixels,
                               size_t row_stride, const recon::FrameMask& mask,
                               const glm::dmat4& T_reference_pixel, int threads) {
  recon::PasteCounts total;
  const int h = mask.height(), gap = volume.rows_apart_for_threads(T_reference_pixel);
  // Bands of rows, each followed by `gap` rows no two bands can share a voxel across; the
  // gaps are pasted after the bands, by this thread.
  const int band = threads > 1 ? (h - gap * (threads - 1)) / threads : h;
  if (threads <= 1 || band < gap) {
    total = volume.paste(pixels, row_stride, mask, T_reference_pixel);
  } else {
    std::vector<recon::PasteCounts> counts(static_cast<size_t>(threads));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        const int y0 = t * (band + gap), y1 = t + 1 == threads ? h : y0 + band;
        counts[size_t(t)] = volume.paste(pixels, row_stride, mask, T_reference_pixel, y0, y1);
      });
    for (std::thread& th : pool) th.join();
    for (int t = 0; t + 1 < threads; ++t) {
      const int y0 = t * (band + gap) + band;
      const recon::PasteCounts n =
          volume.paste(pixels, row_stride, mask, T_reference_pixel, y0, y0 + gap);
      total.inserted += n.inserted;
      total.outside += n.outside;
    }
    for (const recon::PasteCounts& n : counts)
      total.inserted += n.inserted, total.outside += n.outside;
  }
  volume.end_frame();
  return total;
}

SequenceReconstruction reconstruct_sequence(const PlusSequence& s, const PlusConfig& c,
                                            const SequenceReconstructionOptions& o) {
  const PlusVolumeReconstruction& v = reconstruction_of(c);
  SequenceReconstruction r;
  r.interpolation =
      o.interpolation ? *o.interpolation : parse_interpolation(v.interpolation, "Interpolation");
  r.compounding =
      o.compounding ? *o.compounding : parse_compounding(v.compounding, "CompoundingMode");
  const recon::FrameMask mask = frame_mask(s, v);
  r.frames = place_frames(s, c, o);
  std::vector<glm::dmat4> placed;
  for (const PlacedFrame& f : r.frames) {
    // The extent covers every frame that is placed, left-out ones included, so a
    // leave-one-out volume shares the full one's grid.
    if (f.placed() || f.placement == Placement::left_out) placed.push_back(f.T_reference_pixel);
    r.frames_invalid +=
        f.placement == Placement::invalid_transform || f.placement == Placement::image_invalid;
    r.frames_in_gap += f.placement == Placement::tracker_gap;
    r.frames_left_out += f.placement == Placement::left_out;
  }
  const glm::dvec3 spacing = o.spacing ? *o.spacing : v.output_spacing;
  if (o.grid) {
    r.grid = *o.grid;
  } else if (v.output_extent && v.output_origin && !o.spacing) {
    r.grid.origin = *v.output_origin;
    r.grid.spacing = spacing;
    const auto& e = *v.output_extent;
    r.grid.dims = {e[1] - e[0] + 1, e[3] - e[2] + 1, e[5] - e[4] + 1};
    r.grid.origin += glm::dvec3(e[0], e[2], e[4]) * spacing;
  } else {
    r.grid = recon::output_extent(placed, mask, spacing);
  }
  recon::ReconstructionVolume volume(r.grid, r.interpolation, r.compounding);
  const auto t0 = std::chrono::steady_clock::now();
  const size_t total = r.frames.size();
  for (size_t k = 0; k < total; ++k) {
    const PlacedFrame& f = r.frames[k];
    if (o.progress) o.progress(k, total);
    if (!f.placed()) continue;
    const recon::PasteCounts n = paste_frame(volume, s.frame_pixels(k).data(), size_t(s.width),
                                             mask, f.T_reference_pixel, o.threads);
    r.pixels.inserted += n.inserted;
    r.pixels.outside += n.outside;
    ++r.frames_pasted;
  }
  if (o.progress) o.progress(total, total);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::vector<recon::HoleFillingStep> steps =
      o.hole_filling ? *o.hole_filling : hole_filling_steps(v);
  if (!steps.empty()) {
    const auto t1 = std::chrono::steady_clock::now();
    recon::HoleFiller filler(r.grid, steps);
    r.filled.assign(size_t(r.grid.voxel_count()), 0);
    filler.record_filled(r.filled.data());
    r.holes = filler.fill_all(volume);
    r.fill_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  r.values.assign(volume.values(), volume.values() + r.grid.voxel_count());
  r.weights.assign(volume.weights(), volume.weights() + r.grid.voxel_count());
  return r;
}

}  // namespace vista
