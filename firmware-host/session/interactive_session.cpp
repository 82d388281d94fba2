// The session's threads and the display loop. Everything the render and control threads use
// is allocated in the constructor; their loops only copy into preallocated storage.
#include "firmware-host/session/interactive_session.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>
#include <thread>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/display/window.h"
#include "firmware-host/devices/hid_reader.h"
#include "firmware-host/devices/hid_sinks.h"
#include "firmware-host/devices/video_reader.h"
#include "firmware-host/session/video_background.h"

#include <linux/videodev2.h>
#include "core/rt/pose_history.h"
#include "core/rt/spsc_ring.h"
#include "core/rt/triple_buffer.h"
#include "firmware-host/dose_link/dose_link_client.h"
#include "firmware-host/recon/live_reconstruction.h"
#include "firmware-host/recon/plus_server_client.h"
#include "firmware-host/session/control_panel.h"
#include "firmware-host/session/sink_queue.h"
#include "firmware-host/session/window_controls.h"
#include "render/beam_outline.h"
#include "render/bitmap_font.h"
#include "render/head_tracked_view.h"
#include "render/legend.h"
#include "render/stereo_layout.h"

namespace vista {
namespace {

constexpr int kSlots = 4;         // output frames in flight between render and display
constexpr int kWarmupFrames = 3;  // render frames before the steady state is declared
constexpr int kWarmupTicks = 10;  // control ticks likewise
constexpr int64_t kControlPeriodNs = 4'000'000;  // 250 Hz
constexpr size_t kEditLog = 256;                 // edit send times kept, by edit id
constexpr int64_t kMaxPredictionNs = 50'000'000;
constexpr int64_t kIdleRefreshNs = 100'000'000;  // a still picture's status line, 10 Hz

void sleep_ns(int64_t ns) {
  std::this_thread::sleep_for(std::chrono::nanoseconds(ns));
}

StereoLayout layout_of(SessionDescription::Stereo s) {
  return StereoLayout(int(s));  // same order
}

// Tracker space to patient space for head-tracked views: the nominal eye onto the orbit
// camera's eye, the screen's axes onto the camera's, the screen (scaled) onto the target
// plane. An HMD keeps life size.
struct TrackerToPatient {
  glm::dmat3 rotation{1.0};
  double scale = 1.0;
  glm::dvec3 eye_patient{0.0}, nominal_eye{0.0};
  glm::dvec3 point(const glm::dvec3& p) const {
    return eye_patient + scale * (rotation * (p - nominal_eye));
  }
};

TrackerToPatient tracker_to_patient(const SessionDescription& v, const Camera& c, double distance) {
  const glm::dvec3 rs = glm::normalize(v.screen_lower_right - v.screen_lower_left);
  const glm::dvec3 us = glm::normalize(v.screen_upper_left - v.screen_lower_left);
  const glm::dvec3 ns = glm::cross(rs, us);
  const glm::dmat3 screen(rs, us, ns), camera(c.right, c.up, -c.forward);
  TrackerToPatient t;
  t.rotation = camera * glm::transpose(screen);
  t.eye_patient = c.eye;
  t.nominal_eye = v.nominal_eye;
  if (v.view == SessionDescription::View::screen) {
    const glm::dvec3 centre =
        0.5 * (v.screen_lower_right + v.screen_upper_left);  // diagonal midpoint
    t.scale = distance / glm::dot(v.nominal_eye - centre, ns);
  }
  return t;
}

}  // namespace

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.count = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
  };
  p.p50 = at(0.5);
  p.p90 = at(0.9);
  p.p99 = at(0.99);
  p.max = v.back();
  return p;
}

std::string SessionSummary::text() const {
  char buf[2048];
  auto line = [](const char* name, const Percentiles& p) {
    char b[192];
    if (p.count == 0)
      std::snprintf(b, sizeof b, "  %-22s none measured\n", name);
    else
      std::snprintf(b, sizeof b, "  %-22s p50 %6.1f  p90 %6.1f  p99 %6.1f  max %6.1f ms  (%zu)\n",
                    name, p.p50, p.p90, p.p99, p.max, p.count);
    return std::string(b);
  };
  std::snprintf(buf, sizeof buf,
                "session: %llu frames in %.1f s (%.1f a second), %llu renders waited for the "
                "display\n",
                static_cast<unsigned long long>(frames), seconds,
                seconds > 0 ? double(frames) / seconds : 0.0,
                static_cast<unsigned long long>(renders_dropped));
  std::string out = buf;
  out += line("frame time", frame_ms);
  out += line("head motion-to-photon", head_to_photon_ms);
  out += line("joystick-to-photon", input_to_photon_ms);
  out += line("beam edit-to-dose shown", dose_latency_ms);
  if (sink_frames_written + sink_frames_dropped > 0) {
    std::snprintf(buf, sizeof buf,
                  "  sinks: %llu frames written, %llu dropped while the writer was behind\n",
                  static_cast<unsigned long long>(sink_frames_written),
                  static_cast<unsigned long long>(sink_frames_dropped));
    out += buf;
  }
  std::snprintf(
      buf, sizeof buf,
      "  dose: %llu revisions shown, %llu beam edits sent (%llu refused by a full "
      "queue), link connected %llu times, dropped %llu\n",
      static_cast<unsigned long long>(dose_revisions_shown),
      static_cast<unsigned long long>(edits_sent), static_cast<unsigned long long>(edits_dropped),
      static_cast<unsigned long long>(link_connects), static_cast<unsigned long long>(link_drops));
  out += buf;
  out += devices;
  out += ultrasound;
  return out;
}

struct InteractiveSession::Impl {
  LoadedScene& scene;
  SessionOptions o;
  SessionDevices devices;
  StereoLayout layout;
  glm::ivec2 eye_size;
  SteeringLimits limits;
  SteeringState initial;

  // Devices.
  rt::PoseHistory head_history{2048, {100'000'000, kMaxPredictionNs}};
  devices::JoystickSink joystick_sink, six_dof_sink;
  devices::HeadTrackerSink head_sink{head_history};
  std::vector<std::unique_ptr<devices::HidReader>> readers;
  devices::HidReader* joystick_reader = nullptr;
  devices::HidReader* six_dof_reader = nullptr;
  devices::HidReader* head_reader = nullptr;
  std::unique_ptr<DoseLinkClient> link;

  // Video see-through: the camera, its pose history, and what feeds it.
  rt::PoseHistory camera_history{1024, {200'000'000, 0}};
  std::unique_ptr<devices::VideoReader> video;
  std::unique_ptr<devices::PoseTrackerSink> camera_sink;
  std::thread camera_thread;
  v4l2::CapturedFrame held_video;
  bool holding_video = false, have_background = false;
  int64_t video_t_ns = 0;
  RgbImage background;  // the held frame at the eye's size

  // Freehand ultrasound: the grabber, the probe's and reference's poses, the reconstruction.
  rt::PoseHistory probe_history{4096, {200'000'000, 0}}, reference_history{4096, {200'000'000, 0}};
  bool has_reference = false;
  std::unique_ptr<UltrasoundFrameSource> us_frames;  // a grabber or a PlusServer
  PlusServerClient* plus = nullptr;                  // us_frames when it is a PlusServer
  std::unique_ptr<devices::PoseTrackerSink> us_sink;
  std::unique_ptr<LiveReconstruction> recon;
  std::thread us_pose_thread;
  size_t us_outline_first = 0;  // the probe image's 4 segments in `lines`
  uint64_t last_us_publication = 0;

  // Control -> render.
  rt::TripleBuffer<SteeringState> steering, panel_steering;  // to render; to the panel
  std::atomic<int> moving_spacing{2};                        // the panel's trade-off
  std::vector<std::string> beam_names;
  std::vector<BeamDescription> described_beams;  // colours and outline flags, by beam
  rt::SpscRing<ControlCommand, 64> commands;     // display -> control
  std::array<std::atomic<int64_t>, kEditLog> edit_sent_ns{};
  std::atomic<uint64_t> edits_sent{0}, edits_dropped{0};

  // Render -> display.
  struct Slot {
    RgbImage image;
    SessionFrame info;
  };
  std::array<Slot, kSlots> slots;
  rt::SpscRing<uint8_t, 8> free_slots, ready_slots;
  std::atomic<uint64_t> renders_waited{0};
  std::atomic<int64_t> present_delay_ns{15'000'000};  // render start to present, smoothed

  // Render thread state.
  RenderScene rs;
  std::vector<LineSegment> lines;  // fixed part then beam outlines
  size_t fixed_lines = 0;
  std::array<Beam, kMaxSessionBeams> drawn_beams{};
  std::vector<float> base_iso, base_contours;
  Plane base_plane{};
  int cut_polygon = -1;
  FrameRenderer renderer;
  std::array<Frame, 2> frames;
  std::array<RgbImage, 2> eye_images;  // HMD: pre-distorted copies
  Legend legend;
  uint64_t last_version = ~0ull;
  int outlined_selection = 0;
  uint64_t last_publication = ~0ull;
  // After a moving frame: refine once, then complete a band of rows a frame, then rest.
  enum class Still : uint8_t { moving, refined, resting };
  Still still = Still::moving;
  bool last_link_up = false;
  int64_t last_frame_ns = 0;
  SessionFrame last_info;
  RgbImage composed;  // the last rendered picture without its status line

  uint64_t last_shown_us_frames = 0;  // display thread
  std::atomic<bool> running{false}, stop_requested{false};
  std::thread control_thread, render_thread;

  Impl(LoadedScene& s, SessionOptions opt, SessionDevices d)
      : scene(s),
        o(std::move(opt)),
        devices(std::move(d)),
        layout(layout_of(o.view.stereo)),
        joystick_sink(o.controls.dead_zone),
        six_dof_sink(o.controls.dead_zone),
        renderer(o.threads) {
    eye_size = eye_image_size(layout, o.view.width, o.view.height);
    described_beams = scene_beams(scene);
    std::vector<Beam> b;
    for (const auto& bd : described_beams) b.push_back(bd.beam);
    if (b.size() > size_t(kMaxSessionBeams))
      throw InputError(scene.description.file.string(),
                       "a session steers at most " + std::to_string(kMaxSessionBeams) + " beams");
    initial = initial_steering(scene.description, b);
    for (int k = 0; k < 3; ++k) steering.slot(k) = panel_steering.slot(k) = initial;
    for (const Beam& beam : b) beam_names.push_back(beam.name);
    moving_spacing = std::max(o.moving.sampling.final_spacing, 1);
    if (scene.anatomy) {
      const GridGeometry& g = scene.anatomy->geometry();
      limits.max_cut_offset_mm =
          0.5 * glm::length(g.patient_from_index(g.dims - 1) - g.patient_from_index(glm::ivec3(0)));
    }
    drawn_beams = initial.beams;
    // The render scene and everything its loop resizes, at their largest.
    rs = scene.render;
    for (const auto& sfc : rs.dose_surfaces) base_iso.push_back(sfc.value);
    base_contours = rs.cut_plane.contour_levels;
    cut_polygon = rs.cut_plane.polygon_index;
    if (cut_polygon >= 0) {
      rs.polygons[size_t(cut_polygon)].vertices.reserve(kMaxBoxSection);
      base_plane = scene.description.cut_plane->plane;
    }
    lines = scene.description.lines;
    if (scene.ultrasound && scene.description.ultrasound->outlines) {
      // The grid's box, and four segments for the newest frame's outline (hidden until one).
      std::array<LineSegment, 12> box;
      grid_box_outline(scene.ultrasound->patient_grid(), kUltrasoundBoxColor, 1.0f, box);
      lines.insert(lines.end(), box.begin(), box.end());
      us_outline_first = lines.size();
      lines.resize(lines.size() + 4, LineSegment{{}, {}, kUltrasoundProbeColor, 2.0f, 0.0f});
    }
    fixed_lines = lines.size();
    lines.reserve(fixed_lines + size_t(kMaxSessionBeams) * kBeamOutlineSegments);
    rebuild_outlines(initial);
    rs.lighting.lights.reserve(scene.description.lights.size());
    for (Slot& sl : slots) sl.image = RgbImage(o.view.width, o.view.height);
    composed = RgbImage(o.view.width, o.view.height);
    for (uint8_t k = 0; k < kSlots; ++k) free_slots.push(k);
    for (RgbImage& e : eye_images) e = RgbImage(eye_size.x, eye_size.y);
    auto add_reader = [&](const char* name, const SessionDevices::Opener& open,
                          devices::HidReportSink& sink) -> devices::HidReader* {
      if (!open) return nullptr;
      devices::HidReaderOptions ro;
      ro.name = name;
      ro.open = open;
      ro.quiet = o.quiet;
      readers.push_back(std::make_unique<devices::HidReader>(ro, sink));
      return readers.back().get();
    };
    joystick_reader = add_reader("joystick", devices.joystick, joystick_sink);
    six_dof_reader = add_reader("6-DoF controller", devices.six_dof, six_dof_sink);
    head_reader = add_reader("head tracker", devices.head_tracker, head_sink);
    if (o.view.view == SessionDescription::View::video) {
      if (!devices.video_system)
        throw InputError(o.view.video.where, "video see-through needs a camera");
      v4l2::CaptureSettings cs;
      // Grey first (ultrasound grabbers), then colour without and with chroma subsampling.
      cs.formats = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_YUYV};
      video = std::make_unique<devices::VideoReader>(*devices.video_system, devices.video_path, cs,
                                                     o.quiet);
      background = RgbImage(eye_size.x, eye_size.y);
      if (devices.camera_tracker) {
        std::array<rt::PoseHistory*, devices::PoseTrackerSink::kMaxSensors> h{};
        h[size_t(std::clamp(devices.camera_sensor, 0, 7))] = &camera_history;
        camera_sink = std::make_unique<devices::PoseTrackerSink>(h);
        add_reader("camera tracker", devices.camera_tracker, *camera_sink);
      }
    }
    if (scene.ultrasound) {
      const UltrasoundDescription& ud = scene.ultrasound->description;
      if (ud.source == UltrasoundDescription::Source::plus) {
        PlusServerSettings ps;
        ps.server = net::parse_endpoint(ud.server, ud.where + ".server");
        ps.image_device = ud.image_device;
        ps.embedded_pose = ud.embedded_pose;
        ps.probe_transform = ud.probe_tool;
        ps.reference_transform = ud.reference_tool;
        if (!o.quiet) ps.log = stderr_log("PlusServer");
        ps.hook = o.realtime_hook;
        has_reference = !ud.embedded_pose && !ud.reference_tool.empty();
        auto client = std::make_unique<PlusServerClient>(
            ps, &probe_history, has_reference ? &reference_history : nullptr);
        plus = client.get();
        us_frames = std::move(client);
      } else if (devices.ultrasound_system) {
        v4l2::CaptureSettings cs;
        cs.formats = {V4L2_PIX_FMT_GREY};  // B-mode grabbers deliver grey
        // Every frame counts for a reconstruction: hold up to six while it catches up on a
        // burst, with two more buffers for the driver to stream into.
        cs.buffers = 8;
        us_frames = std::make_unique<VideoFrames>(std::make_unique<devices::VideoReader>(
            *devices.ultrasound_system, devices.ultrasound_path, cs, o.quiet, 6));
        has_reference = devices.reference_poses || devices.reference_sensor >= 0;
        if (devices.ultrasound_tracker) {
          std::array<rt::PoseHistory*, devices::PoseTrackerSink::kMaxSensors> h{};
          h[size_t(std::clamp(devices.probe_sensor, 0, 7))] = &probe_history;
          if (devices.reference_sensor >= 0)
            h[size_t(std::min(devices.reference_sensor, 7))] = &reference_history;
          us_sink = std::make_unique<devices::PoseTrackerSink>(h);
          add_reader("ultrasound tracker", devices.ultrasound_tracker, *us_sink);
        }
      }
      if (us_frames)
        recon = std::make_unique<LiveReconstruction>(*scene.ultrasound, *us_frames, probe_history,
                                                     has_reference ? &reference_history : nullptr,
                                                     o.realtime_hook, o.quiet);
    }
    if (o.dose_engine) {
      DoseLinkSettings ls;
      ls.engine = *o.dose_engine;
      ls.voxel = o.dose_voxel;
      ls.publish_partial = o.view.partial_dose;
      if (!o.quiet) ls.log = stderr_log("dose link");
      link = std::make_unique<DoseLinkClient>(ls);
    }
  }

  void rebuild_outlines(const SteeringState& s) {
    size_t n = fixed_lines;
    lines.resize(fixed_lines + size_t(s.beam_count) * kBeamOutlineSegments);  // within capacity
    for (int b = 0; b < s.beam_count; ++b) {
      const Beam& beam = s.beams[size_t(b)];
      drawn_beams[size_t(b)] = beam;
      const BeamDescription& d = described_beams[size_t(b)];
      if (!d.outline) continue;
      const float width = b == s.selected_beam ? 2.5f : 1.5f;  // the steered beam stands out
      beam_outline(
          beam, beam.sad_mm + 150.0, d.color, width,
          std::span<LineSegment, kBeamOutlineSegments>(lines.data() + n, kBeamOutlineSegments));
      n += kBeamOutlineSegments;
    }
    lines.resize(n);
  }

  // ---- control thread -------------------------------------------------------------------

  void control_loop() {
    SteeringState state = initial;
    std::array<Beam, kMaxSessionBeams> sent = initial.beams;
    EditPacer pacer(o.controls.edit_rate_hz, o.controls.edits_in_flight);
    igtl::BeamEdit edit;
    edit.beam = initial.beams[0];
    edit.beam.name.reserve(64);
    uint32_t edit_id = 0;
    uint64_t seen_connects = 0;
    hid::AxisState js, sd;
    bool have_js = false, have_sd = false;
    uint64_t js_buttons = 0;
    int64_t last = monotonic_ns();
    int ticks = 0;
    bool steady = false;
    while (running.load(std::memory_order_acquire)) {
      if (++ticks == kWarmupTicks && o.realtime_hook) {
        o.realtime_hook("control", true);
        steady = true;
      }
      const int64_t now = monotonic_ns();
      // Rate control integrates over real time; a stall longer than this (a suspended process)
      // must not turn into one huge jump.
      const double dt = double(std::min<int64_t>(now - last, 200'000'000)) * 1e-9;
      last = now;
      bool changed = false;
      if (joystick_sink.latest(&js)) have_js = true;
      if (have_js && joystick_reader->state() == devices::DeviceState::running) {
        changed = apply_joystick(o.controls, js, js_buttons, dt, state, initial, limits);
        js_buttons = js.buttons;
      } else {
        js_buttons = 0;  // a lost stick steers nothing; its buttons press afresh on return
      }
      if (six_dof_sink.latest(&sd)) have_sd = true;
      if (have_sd && six_dof_reader->state() == devices::DeviceState::running &&
          apply_six_dof(o.controls, hid::six_dof_motion(sd), dt, state, limits)) {
        state.input_t_ns = sd.t_ns;
        changed = true;
      }
      ControlCommand c;
      while (commands.pop(&c)) changed = apply_command(c, state) || changed;
      if (changed) {
        steering.back() = state;
        steering.publish();
        panel_steering.back() = state;
        panel_steering.publish();
      }
      if (link) {
        const DoseLinkStats& st = link->stats();
        const uint64_t connects = st.connects.load(std::memory_order_relaxed);
        if (connects != seen_connects) {
          // A (re)started engine computes the scene's beams: send whatever differs.
          seen_connects = connects;
          sent = initial.beams;
        }
        if (st.connected.load(std::memory_order_relaxed))
          for (int b = 0; b < state.beam_count; ++b) {
            if (!beam_differs(state.beams[size_t(b)], sent[size_t(b)])) continue;
            if (!pacer.may_send(now, edit_id, st.edits_included.load(std::memory_order_relaxed)))
              break;
            edit.edit_id = edit_id + 1;
            edit.beam_index = uint16_t(b);
            edit.beam = state.beams[size_t(b)];
            if (link->send_edit(edit)) {
              ++edit_id;
              edit_sent_ns[edit_id % kEditLog].store(now, std::memory_order_relaxed);
              edits_sent.fetch_add(1, std::memory_order_relaxed);
              sent[size_t(b)] = state.beams[size_t(b)];
              pacer.sent(now);
            } else {
              edits_dropped.fetch_add(1, std::memory_order_relaxed);
            }
            break;  // one edit per tick
          }
      }
      const int64_t next = now + kControlPeriodNs - monotonic_ns();
      if (next > 0) sleep_ns(next);
    }
    if (steady && o.realtime_hook) o.realtime_hook("control", false);
  }

  bool apply_command(const ControlCommand& c, SteeringState& s) {
    switch (c.kind) {
      case ControlCommand::Kind::steer:
        return steer(c.target, c.value, s, limits);
      case ControlCommand::Kind::set:
        return set_value(c.target, c.value, s, limits);
      case ControlCommand::Kind::action:
        return apply_action(c.action, s, initial);
      case ControlCommand::Kind::select_beam: {
        const int b = int(c.value);
        if (b < 0 || b >= s.beam_count || b == s.selected_beam) return false;
        s.selected_beam = b;
        ++s.version;
        return true;
      }
    }
    return false;
  }

  // ---- render thread --------------------------------------------------------------------

  // The scene as the steering state and the newest dose say, updated in place.
  void update_scene(const SteeringState& s, const DoseRevision* dose,
                    const UltrasoundGeneration* us) {
    rs.mode = s.mode;
    if (us) {
      rs.ultrasound = &us->volume;
      if (us->frame_size.x > 0 && us_outline_first > 0)
        image_outline(us->T_patient_pixel, us->frame_size, kUltrasoundProbeColor, 2.0f,
                      std::span<LineSegment, 4>(lines.data() + us_outline_first, 4));
    }
    float dose_scale = 1.0f;
    if (dose) {
      rs.dose = dose->volume.get();
      if (o.dose_relative) dose_scale = std::max(dose->volume->max_value(), 1e-6f);
    }
    for (size_t i = 0; i < base_iso.size(); ++i)
      rs.dose_surfaces[i].value = base_iso[i] * dose_scale * float(s.iso_scale);
    for (size_t i = 0; i < base_contours.size(); ++i)
      rs.cut_plane.contour_levels[i] = base_contours[i] * dose_scale * float(s.contour_scale);
    if (s.version == last_version) return;
    if (cut_polygon >= 0) {
      Polygon& p = rs.polygons[size_t(cut_polygon)];
      rs.cut_plane.polygon_index = -1;
      p.hide();
      if (s.cut_plane_visible) {
        const glm::dvec3 n = glm::normalize(s.cut_tilt * base_plane.normal);
        const Plane plane{base_plane.point + base_plane.normal * s.cut_offset_mm, n};
        const GridGeometry* grid = scene.anatomy ? &scene.anatomy->geometry()
                                   : rs.dose     ? &rs.dose->geometry()
                                   : recon       ? &recon->patient_grid()
                                                 : nullptr;
        std::array<glm::dvec3, kMaxBoxSection> v;
        const int count =
            grid ? clip_plane_to_box(plane, grid->T_patient_index(), grid->dims, v) : 0;
        p.vertices.assign(v.begin(), v.begin() + count);
        if (count >= 3 && p.try_finalize()) rs.cut_plane.polygon_index = cut_polygon;
      }
    }
    bool outlines = false;
    for (int b = 0; b < s.beam_count; ++b)
      outlines = outlines || beam_differs(s.beams[size_t(b)], drawn_beams[size_t(b)]);
    if (outlines || s.selected_beam != outlined_selection) rebuild_outlines(s);
    outlined_selection = s.selected_beam;
  }

  // Takes the newest captured frame (giving back the one held before) as the background; true
  // when there was a new one.
  bool poll_video() {
    if (!video) return false;
    v4l2::CapturedFrame f;
    bool got = false;
    while (video->next(&f)) {
      if (holding_video) video->release(held_video);
      held_video = f;
      holding_video = got = true;
    }
    if (got) {
      have_background = video_to_rgb(video->format(), video->pixels(held_video), background);
      video_t_ns = held_video.t_ns;
    }
    return got;
  }

  // The tracked video camera at the held frame's capture time, so the rendering registers with
  // what the camera saw; the orbit camera until a frame with a known pose arrives.
  Camera video_camera(const SteeringState& s, SessionFrame& info) {
    const SessionDescription::Video& v = o.view.video;
    Pose sensor;
    info.video_frame_ns = video_t_ns;
    const v4l2::CaptureFormat f = holding_video ? video->format() : v4l2::CaptureFormat{};
    if (!holding_video || f.width <= 0 ||
        camera_history.at(video_t_ns, &sensor) != rt::PoseLookup::ok)
      return orbit_camera(s.orbit, eye_size.x, eye_size.y);
    info.camera_tracked = true;
    const glm::dmat4 T_patient_camera =
        v.T_patient_tracker * matrix_from_pose(sensor) * v.T_sensor_camera;
    const double sx = double(eye_size.x) / f.width, sy = double(eye_size.y) / f.height;
    return intrinsic_camera(T_patient_camera, v.intrinsics[0] * sx, v.intrinsics[1] * sy,
                            (v.intrinsics[2] + 0.5) * sx - 0.5, (v.intrinsics[3] + 0.5) * sy - 0.5,
                            eye_size.x, eye_size.y);
  }

  // The camera of `eye` (-1: the centre) for this instant; head-tracked views sample the pose
  // predicted to when the frame will be on the display.
  Camera eye_camera(const SteeringState& s, int eye, int64_t* head_sample_ns) {
    const Camera centre = orbit_camera(s.orbit, eye_size.x, eye_size.y);
    const double ipd = scene.description.camera.ipd_mm.value_or(o.view.ipd_mm);
    if (o.view.view == SessionDescription::View::orbit) {
      if (eye < 0) return centre;
      const double conv = scene.description.camera.convergence_mm.value_or(s.orbit.distance_mm);
      return stereo_pair(centre, ipd, conv)[size_t(eye)];
    }
    rt::PoseSample newest;
    if (!head_history.latest(&newest)) return centre;  // no tracker yet: the orbit view
    const int64_t ahead = o.view.prediction_ms >= 0
                              ? int64_t(o.view.prediction_ms * 1e6)
                              : present_delay_ns.load(std::memory_order_relaxed);
    Pose head;
    if (head_history.at(monotonic_ns() + std::min(ahead, kMaxPredictionNs), &head) !=
        rt::PoseLookup::ok)
      head = newest.pose;
    *head_sample_ns = std::max(*head_sample_ns, newest.t_ns);
    // An IMU knows only where the head points: the eyes stay at the nominal position.
    if (!head_sink.positional()) head.position = o.view.nominal_eye;
    const TrackerToPatient T = tracker_to_patient(o.view, centre, s.orbit.distance_mm);
    const glm::dvec3 p = T.point(head.position);
    const glm::dquat q = glm::quat_cast(T.rotation) * head.orientation;
    if (o.view.view == SessionDescription::View::hmd) {
      HmdOptics optics;
      optics.ipd_mm = ipd;
      for (auto& f : optics.fov)
        f = {glm::radians(o.view.hmd_fov_deg[0]), glm::radians(o.view.hmd_fov_deg[1]),
             glm::radians(o.view.hmd_fov_deg[2]), glm::radians(o.view.hmd_fov_deg[3])};
      return hmd_eye_cameras(p, q, optics, eye_size.x, eye_size.y)[size_t(std::max(eye, 0))];
    }
    const ScreenCorners screen{T.point(o.view.screen_lower_left),
                               T.point(o.view.screen_lower_right),
                               T.point(o.view.screen_upper_left)};
    Camera cam = centre;
    if (eye < 0) {
      screen_camera(p, screen, eye_size.x, eye_size.y, &cam);
      return cam;
    }
    std::array<Camera, 2> cams;
    if (screen_stereo_cameras(p, q, ipd * T.scale, screen, eye_size.x, eye_size.y, &cams))
      return cams[size_t(eye)];
    return cam;
  }

  void draw_status(RgbImage& img, const SessionFrame& f, double fps) {
    const DoseLinkStats* st = link ? &link->stats() : nullptr;
    char dose[64] = "no dose link";
    if (st) {
      if (f.dose_revision == 0)
        std::snprintf(dose, sizeof dose, "dose waiting, link %s",
                      st->connected.load() ? "up" : "LOST");
      else if (f.dose_partial)
        std::snprintf(dose, sizeof dose, "dose r%u arriving %d/%d, link %s", f.dose_revision,
                      f.dose_slices_received, f.dose_slices, st->connected.load() ? "up" : "LOST");
      else
        std::snprintf(dose, sizeof dose, "dose r%u %.1f s old, link %s", f.dose_revision,
                      double(f.render_end_ns - shown_dose_ns) * 1e-9,
                      st->connected.load() ? "up" : "LOST");
    }
    auto state = [](const devices::HidReader* r) {
      return r ? devices::device_state_name(r->state()) : "-";
    };
    char text[192];
    if (recon)
      std::snprintf(text, sizeof text, "%.1f fps  spacing %d  %s  ultrasound %llu frames, g%llu",
                    fps, f.spacing, dose, static_cast<unsigned long long>(f.ultrasound_frames),
                    static_cast<unsigned long long>(f.ultrasound_publication));
    else
      std::snprintf(text, sizeof text,
                    "%.1f fps  spacing %d  %s  joystick %s  head %s  beam %d %.0f deg", fps,
                    f.spacing, dose, state(joystick_reader), state(head_reader),
                    f.selected_beam + 1, f.gantry_deg);
    const int scale = img.height >= 700 ? 2 : 1;
    const int y = img.height - (kGlyphHeight + 4) * scale;
    for (int yy = y - 2 * scale; yy < img.height; ++yy)
      for (int x = 0; x < img.width; ++x) img.blend(x, yy, glm::vec3(0.0f), 0.55f);
    draw_text(img, 4 * scale, y, text, glm::vec3(0.85f), scale);
  }
  int64_t shown_dose_ns = 0;

  // One eye into `target` (its image, or the pre-distortion buffer for an HMD).
  enum class Pass : uint8_t { moving, refine, complete };
  // Returns false while a `complete` pass leaves rows to cast.
  bool render_eye(int eye, const SteeringState& s, Pass pass, SessionFrame& info, RgbImage& out) {
    Frame& frame = frames[size_t(std::max(eye, 0))];
    const bool see_through = video != nullptr;
    const Camera cam =
        see_through ? video_camera(s, info) : eye_camera(s, eye, &info.head_sample_ns);
    if (eye <= 0) resolve_lights(scene.description.lights, cam, rs.lighting);
    FrameSettings fast = o.moving;
    fast.sampling.final_spacing = moving_spacing.load(std::memory_order_relaxed);
    fast.sampling.start_spacing =
        std::max(fast.sampling.start_spacing, fast.sampling.final_spacing);
    const bool moving = pass == Pass::moving;
    bool done = true;
    if (moving)
      renderer.render(rs, cam, fast, frame);
    else if (pass == Pass::refine)
      renderer.refine(rs, cam, o.still, frame);
    else
      done = renderer.complete(rs, cam, o.still, frame, o.complete_rows);
    info.spacing = frame.spacing;
    info.every_pixel = frame.completed_rows >= frame.lattice.points_y();
    draw_lines(lines, cam, frame.lattice, frame.spacing, frame.image, frame.line_depth,
               renderer.pool());
    if (see_through && have_background)
      renderer.resolve(frame, background, frame.display);
    else
      renderer.resolve(frame, rs.background, frame.display);
    if (o.view.view == SessionDescription::View::hmd) {
      LensDistortion d;
      d.k = o.view.hmd_k;
      d.scale = o.view.hmd_scale;
      predistort(frame.display, d, &eye_images[size_t(std::max(eye, 0))]);
      compose_eye(layout, std::max(eye, 0), eye_images[size_t(std::max(eye, 0))], out);
    } else {
      compose_eye(layout, std::max(eye, 0), frame.display, out);
    }
    return done;
  }

  // Whether the head moves: its newest pose is away from the one 100 ms before it, or from the
  // one the last rendered frame used (so slow drift adds up), by more than a tracker's jitter at
  // rest (0.05 mm, 0.006 degrees). A head held still lets the picture refine; one in motion
  // does not, even between two of its samples (the view moves with the prediction).
  Pose last_rendered_head;
  bool head_rendered = false;
  static bool poses_differ(const Pose& a, const Pose& b) {
    return glm::distance(a.position, b.position) > 0.05 ||
           std::abs(glm::dot(a.orientation, b.orientation)) < std::cos(0.5e-4);
  }
  bool head_moved() {
    rt::PoseSample newest;
    if (!head_history.latest(&newest)) return false;  // no tracker yet: the orbit view
    Pose before;
    // A tracker not yet 100 ms old counts as moving.
    const bool in_motion =
        head_history.at(newest.t_ns - 100'000'000, &before) != rt::PoseLookup::ok ||
        poses_differ(before, newest.pose);
    const bool moved = in_motion || !head_rendered || poses_differ(newest.pose, last_rendered_head);
    if (moved) {
      last_rendered_head = newest.pose;
      head_rendered = true;
    }
    return moved;
  }

  void render_loop() {
    uint64_t index = 0;
    int64_t fps_t0 = monotonic_ns();
    double fps = 0;
    bool steady = false;
    const bool tracked = o.view.view != SessionDescription::View::orbit;
    const int64_t period = o.max_fps > 0 ? int64_t(1e9 / o.max_fps) : 0;
    int64_t next_due = monotonic_ns();
    while (running.load(std::memory_order_acquire)) {
      if (index == kWarmupFrames && o.realtime_hook && !steady) {
        o.realtime_hook("render", true);
        steady = true;
      }
      steering.acquire();
      const SteeringState& s = steering.front();
      const DoseRevision* dose = link ? link->latest() : nullptr;
      const uint32_t revision = dose ? dose->info.revision : 0;
      const uint64_t publication = dose ? dose->publication : 0;
      const bool new_video = poll_video();
      const UltrasoundGeneration* us = recon ? recon->latest() : nullptr;
      const uint64_t us_publication = us ? us->publication : 0;
      // Something moved: a coarse frame now. Nothing did: refine the last one once, complete
      // it a band of rows a frame (if asked), then rest.
      const bool changed = s.version != last_version || publication != last_publication ||
                           (tracked && head_moved()) || layout == StereoLayout::frame_sequential ||
                           new_video || us_publication != last_us_publication;
      const bool link_up = link && link->stats().connected.load(std::memory_order_relaxed);
      const bool resting = still == Still::resting;
      const bool idle = !changed && resting && link_up == last_link_up;
      if (idle && monotonic_ns() - last_frame_ns < kIdleRefreshNs) {
        sleep_ns(2'000'000);  // nothing new to show: the last frame stands
        continue;
      }
      uint8_t k;
      if (!free_slots.pop(&k)) {
        renders_waited.fetch_add(1, std::memory_order_relaxed);
        sleep_ns(1'000'000);  // the display is behind: wait for a slot, never block on it
        continue;
      }
      Slot& slot = slots[k];
      SessionFrame& info = slot.info;
      if (idle || (!changed && resting)) {
        // The picture stands; only the status line (dose age, link and device states) moves.
        info = last_info;
        info.index = index++;
        info.repeated = true;
        info.link_up = link_up;
        info.render_start_ns = info.render_end_ns = last_frame_ns = monotonic_ns();
        std::copy(composed.rgb.begin(), composed.rgb.end(), slot.image.rgb.begin());
        draw_status(slot.image, info, fps);
        last_link_up = link_up;
        ready_slots.push(k);
        continue;
      }
      info = {};
      info.index = index;
      info.render_start_ns = monotonic_ns();
      if (dose && publication != last_publication) shown_dose_ns = dose->received_ns;
      update_scene(s, dose, us);
      const Pass pass = changed                  ? Pass::moving
                        : still == Still::moving ? Pass::refine
                                                 : Pass::complete;
      bool done = true;
      if (layout == StereoLayout::frame_sequential) {
        info.eye = int(index % 2);
        render_eye(info.eye, s, Pass::moving, info, slot.image);
      } else if (eyes_per_frame(layout) == 1) {
        done = render_eye(-1, s, pass, info, slot.image);
      } else {
        done = render_eye(0, s, pass, info, slot.image);
        done = render_eye(1, s, pass, info, slot.image) && done;
      }
      if (changed)
        still = Still::moving;
      else if (pass == Pass::refine)
        still = o.complete_rows > 0 ? Still::refined : Still::resting;
      else
        still = done ? Still::resting : Still::refined;
      last_version = s.version;
      last_publication = publication;
      last_us_publication = us_publication;
      info.ultrasound_publication = us_publication;
      info.ultrasound_frames = us ? us->frames : 0;
      info.steering_version = s.version;
      info.input_ns = s.input_t_ns;
      info.dose_revision = revision;
      info.dose_edits = dose && !dose->partial ? dose->info.edits : 0;
      info.dose_partial = dose && dose->partial;
      info.dose_slices = dose ? dose->info.slices : 0;
      info.dose_slices_received = dose ? dose->slices_received : 0;
      info.selected_beam = s.selected_beam;
      info.gantry_deg = s.beam_count ? s.beams[size_t(s.selected_beam)].gantry_deg : 0.0;
      info.camera_yaw_deg = s.orbit.yaw_deg;
      info.camera_distance_mm = s.orbit.distance_mm;
      if (scene.description.legend) {
        const std::string_view unit =
            scene.dose_unit.empty() ? std::string_view("Gy") : std::string_view(scene.dose_unit);
        legend_entries(rs, unit, &legend);
        draw_legend(slot.image, legend, o.view.height >= 700 ? 2 : 1);
      }
      info.render_end_ns = last_frame_ns = monotonic_ns();
      info.link_up = link_up;
      last_link_up = link_up;
      last_info = info;
      std::copy(slot.image.rgb.begin(), slot.image.rgb.end(), composed.rgb.begin());
      const double dt = double(info.render_end_ns - fps_t0) * 1e-9;
      fps_t0 = info.render_end_ns;
      fps = fps == 0 ? 1.0 / std::max(dt, 1e-6) : 0.9 * fps + 0.1 / std::max(dt, 1e-6);
      draw_status(slot.image, info, fps);
      ready_slots.push(k);  // cannot fail: a slot taken from free goes back once
      ++index;
      if (period > 0) {
        next_due += period;
        const int64_t wait = next_due - monotonic_ns();
        if (wait > 0)
          sleep_ns(wait);
        else
          next_due = monotonic_ns();
      }
    }
    if (steady && o.realtime_hook) o.realtime_hook("render", false);
    if (holding_video) video->release(held_video);
    holding_video = false;
  }

  // Polls a recorded probe's (and reference's) poses into their histories (a device thread).
  void ultrasound_pose_loop() {
    TimedPose p;
    while (running.load(std::memory_order_acquire)) {
      const int64_t now = monotonic_ns();
      while (devices.probe_poses(now, &p)) probe_history.push(p);
      if (devices.reference_poses)
        while (devices.reference_poses(now, &p)) reference_history.push(p);
      sleep_ns(1'000'000);
    }
  }

  // Polls a recorded camera's poses into the camera history (a device thread).
  void camera_loop() {
    TimedPose p;
    while (running.load(std::memory_order_acquire)) {
      while (devices.camera_poses(monotonic_ns(), &p)) camera_history.push(p);
      sleep_ns(1'000'000);
    }
  }
};

InteractiveSession::InteractiveSession(LoadedScene& scene, SessionOptions options,
                                       SessionDevices devices)
    : impl_(std::make_unique<Impl>(scene, std::move(options), std::move(devices))) {}

InteractiveSession::~InteractiveSession() {
  stop();
  Impl& m = *impl_;
  m.running = false;
  if (m.render_thread.joinable()) m.render_thread.join();
  if (m.control_thread.joinable()) m.control_thread.join();
  if (m.camera_thread.joinable()) m.camera_thread.join();
  if (m.us_pose_thread.joinable()) m.us_pose_thread.join();
  if (m.recon) m.recon->stop();
  if (m.us_frames) m.us_frames->stop();
  if (m.video) m.video->stop();
  for (auto& r : m.readers) r->stop();
  if (m.link) m.link->stop();
}

void InteractiveSession::stop() {
  impl_->stop_requested = true;
}

bool InteractiveSession::command(const ControlCommand& c) {
  return impl_->commands.push(c);
}

SessionSummary InteractiveSession::run() {
  Impl& m = *impl_;
  const SessionOptions& o = m.o;
  for (auto& r : m.readers) r->start();
  if (m.link) m.link->start();
  if (m.video) m.video->start();
  if (m.us_frames) m.us_frames->start();
  m.running = true;
  if (m.video && m.devices.camera_poses) m.camera_thread = std::thread([&m] { m.camera_loop(); });
  if (m.recon && m.devices.probe_poses)
    m.us_pose_thread = std::thread([&m] { m.ultrasound_pose_loop(); });
  if (m.recon) m.recon->start();
  m.control_thread = std::thread([&m] { m.control_loop(); });
  m.render_thread = std::thread([&m] { m.render_loop(); });

  std::vector<double> frame_ms, head_ms, input_ms, dose_ms;
  frame_ms.reserve(1 << 16);
  SessionSummary sum;
  const int64_t t0 = monotonic_ns();
  uint64_t presented = 0, last_version = m.initial.version;
  uint32_t last_revision = 0, last_edits = 0;
  int64_t inputs_done_at = 0, last_present = 0;
  double shown_fps = 0;
  std::string failure;
  // Encoding off the display thread: presentation never waits for a sink.
  std::unique_ptr<SinkQueue> sink_queue;
  if (!o.sinks.empty()) sink_queue = std::make_unique<SinkQueue>(o.sinks);
  auto all_inputs_ended = [&] {
    bool any = false;
    for (auto& r : m.readers) {
      any = true;
      if (r->state() != devices::DeviceState::ended) return false;
    }
    if (m.recon && m.devices.ultrasound_ended) {
      // A recorded sweep has ended once every frame played has been taken and published.
      any = true;
      const LiveReconstructionStats& st = m.recon->stats();
      if (!m.devices.ultrasound_ended() ||
          st.frames.load() < m.us_frames->frames() - m.us_frames->dropped() || !m.recon->idle() ||
          m.last_shown_us_frames < st.pasted.load())
        return false;
    }
    return any;
  };
  while (!m.stop_requested) {
    const int64_t now = monotonic_ns();
    if (o.seconds > 0 && now - t0 >= int64_t(o.seconds * 1e9)) break;
    if (o.max_frames > 0 && presented >= o.max_frames) break;
    if (o.stop_when_inputs_end && all_inputs_ended()) {
      const bool dose_caught_up =
          !m.link || m.link->stats().edits_included.load() >= uint32_t(m.edits_sent.load());
      if (dose_caught_up && inputs_done_at == 0) inputs_done_at = now;
      if (inputs_done_at && now - inputs_done_at >= int64_t(o.settle_s * 1e9)) break;
    }
    if (o.window) {
      const WindowInput in = o.window->poll();
      if (in.quit) break;
      std::array<ControlCommand, 4> cmds;
      const int n = window_commands(in, cmds);
      for (int c = 0; c < n; ++c) m.commands.push(cmds[size_t(c)]);
    }
    uint8_t k;
    if (!m.ready_slots.pop(&k)) {
      sleep_ns(1'000'000);
      continue;
    }
    Impl::Slot& slot = m.slots[k];
    try {
      if (o.window && o.panel) {
        m.panel_steering.acquire();
        PanelView v;
        v.steering = &m.panel_steering.front();
        v.beam_names = &m.beam_names;
        v.frame = &slot.info;
        v.fps = shown_fps;
        v.moving_spacing = m.moving_spacing.load();
        v.link = !m.link ? "no dose link"
                 : slot.info.link_up
                     ? "dose link up, revision " + std::to_string(slot.info.dose_revision)
                     : "dose link LOST (last good dose shown)";
        for (auto& r : m.readers)
          v.devices += r->name() + ": " + devices::device_state_name(r->state()) + "  ";
        o.window->present(slot.image, [&] {
          draw_control_panel(
              v, [&](const ControlCommand& c) { m.commands.push(c); },
              [&](int sp) { m.moving_spacing = sp; });
        });
      } else if (o.window) {
        o.window->present(slot.image);
      }
      if (sink_queue) sink_queue->offer(slot.image, presented);
    } catch (const InputError& e) {
      failure = e.what();
      m.free_slots.push(k);
      break;
    }
    SessionFrame& f = slot.info;
    f.present_ns = monotonic_ns();
    if (presented > 0 && !f.repeated)
      shown_fps =
          0.9 * shown_fps + 0.1 * 1e9 / double(std::max<int64_t>(f.present_ns - last_present, 1));
    if (!f.repeated) last_present = f.present_ns;
    const int64_t delay = f.present_ns - f.render_start_ns;
    m.present_delay_ns.store((m.present_delay_ns.load() * 7 + delay) / 8);
    if (!f.repeated) frame_ms.push_back(double(f.render_end_ns - f.render_start_ns) * 1e-6);
    if (f.head_sample_ns > 0 && !f.repeated)
      head_ms.push_back(double(f.present_ns - f.head_sample_ns) * 1e-6);
    if (f.steering_version != last_version && f.input_ns > 0)
      input_ms.push_back(double(f.present_ns - f.input_ns) * 1e-6);
    last_version = f.steering_version;
    if (f.dose_revision != last_revision) ++sum.dose_revisions_shown;
    last_revision = f.dose_revision;
    if (f.dose_edits > last_edits) {
      const int64_t sent = m.edit_sent_ns[f.dose_edits % kEditLog].load();
      if (sent > 0) dose_ms.push_back(double(f.present_ns - sent) * 1e-6);
      last_edits = f.dose_edits;
    }
    m.last_shown_us_frames = std::max(m.last_shown_us_frames, f.ultrasound_frames);
    if (o.on_frame) o.on_frame(f, slot.image);
    m.free_slots.push(k);
    ++presented;
    if (sink_queue && sink_queue->failed()) break;
  }
  if (sink_queue) {
    sink_queue->finish();
    if (sink_queue->failed() && failure.empty()) failure = sink_queue->failure();
    sum.sink_frames_written = sink_queue->written();
    sum.sink_frames_dropped = sink_queue->dropped();
  }
  m.running = false;
  m.render_thread.join();
  m.control_thread.join();
  if (m.camera_thread.joinable()) m.camera_thread.join();
  if (m.us_pose_thread.joinable()) m.us_pose_thread.join();
  if (m.recon) m.recon->stop();
  if (m.us_frames) m.us_frames->stop();
  if (m.video) m.video->stop();
  for (auto& r : m.readers) r->stop();
  if (m.link) m.link->stop();

  sum.frames = presented;
  sum.seconds = double(monotonic_ns() - t0) * 1e-9;
  sum.renders_dropped = m.renders_waited.load();
  sum.frame_ms = percentiles(std::move(frame_ms));
  sum.head_to_photon_ms = percentiles(std::move(head_ms));
  sum.input_to_photon_ms = percentiles(std::move(input_ms));
  sum.dose_latency_ms = percentiles(std::move(dose_ms));
  sum.edits_sent = m.edits_sent.load();
  sum.edits_dropped = m.edits_dropped.load();
  if (m.link) {
    sum.link_connects = m.link->stats().connects.load();
    sum.link_drops = m.link->stats().dropped_connections.load();
  }
  for (auto& r : m.readers) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-16s %s, %llu reports, lost %llu times\n",
                  r->name().c_str(), devices::device_state_name(r->state()),
                  static_cast<unsigned long long>(r->counters().reports.load()),
                  static_cast<unsigned long long>(r->counters().losses.load()));
    sum.devices += line;
  }
  if (m.recon) {
    const LiveReconstructionStats& st = m.recon->stats();
    char line[320];
    std::snprintf(line, sizeof line,
                  "  ultrasound: %llu frames captured (%llu dropped waiting), %llu pasted, skipped "
                  "%llu without a pose, "
                  "%llu in a tracker gap, %llu next to an invalid pose, %llu of another format; "
                  "%llu volume generations (%llu bricks copied), last frame-to-volume %.1f ms\n",
                  static_cast<unsigned long long>(m.us_frames->frames()),
                  static_cast<unsigned long long>(m.us_frames->dropped()),
                  static_cast<unsigned long long>(st.pasted.load()),
                  static_cast<unsigned long long>(st.no_pose.load()),
                  static_cast<unsigned long long>(st.pose_gap.load()),
                  static_cast<unsigned long long>(st.pose_invalid.load()),
                  static_cast<unsigned long long>(st.wrong_format.load()),
                  static_cast<unsigned long long>(st.publications.load()),
                  static_cast<unsigned long long>(st.bricks_copied.load()),
                  double(st.last_frame_to_publication_ns.load()) * 1e-6);
    sum.ultrasound = line;
    if (const PlusServerClient* c = m.plus) {
      const PlusServerStats& ps = c->stats();
      std::snprintf(line, sizeof line,
                    "  PlusServer %s: connected %llu times, dropped %llu; %llu IMAGEs, %llu "
                    "TRANSFORMs; skipped %llu of another format, %llu too large, %llu with six "
                    "waiting; %llu bad messages, %llu ignored\n",
                    m.scene.description.ultrasound->server.c_str(),
                    static_cast<unsigned long long>(ps.connects.load()),
                    static_cast<unsigned long long>(ps.dropped_connections.load()),
                    static_cast<unsigned long long>(ps.images.load()),
                    static_cast<unsigned long long>(ps.transforms.load()),
                    static_cast<unsigned long long>(ps.wrong_format.load()),
                    static_cast<unsigned long long>(ps.too_large.load()),
                    static_cast<unsigned long long>(ps.dropped_full.load()),
                    static_cast<unsigned long long>(ps.bad_messages.load()),
                    static_cast<unsigned long long>(ps.ignored_messages.load()));
      sum.ultrasound += line;
    }
  }
  if (!failure.empty()) throw InputError("session", failure);
  return sum;
}

}  // namespace vista
