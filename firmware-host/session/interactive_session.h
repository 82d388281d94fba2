// The interactive session (`vista run`): HID device readers, the dose link, a control thread
// that turns input into steering and beam edits, a render thread that draws each eye with
// the head pose sampled as late as it can, and the display (the caller's thread) that shows,
// records and measures the frames. They meet only in the real-time primitives: latest-value
// triple buffers, SPSC rings of slot indices into a preallocated frame pool, pose histories
// and the dose link's published revisions.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "drivers/display/frame_sink.h"
#include "drivers/hid/hid_transport.h"
#include "drivers/v4l2/v4l2_system.h"
#include "firmware-host/session/scene_loader.h"
#include "firmware-host/session/steering.h"
#include "io/niu/dose_slab.h"
#include "io/niu/tcp_socket.h"

namespace vista {

class Window;

// What the window's user did, for the control thread (keys, mouse, the control panel).
struct ControlCommand {
  enum class Kind : uint8_t { steer, set, action, select_beam } kind = Kind::steer;
  SteerTarget target = SteerTarget::none;
  SteerAction action = SteerAction::none;
  double value = 0;  // steer: amount; set: value; select_beam: index
};

struct SessionDevices {
  using Opener = std::function<std::unique_ptr<hid::HidTransport>()>;
  Opener joystick, six_dof, head_tracker;  // empty: not used
  // Video see-through: the camera's V4L2 node behind its system-call seam, and its pose from a
  // pose tracker's sensor, or polled from a source (a recorded sequence's own poses: the next
  // pose due at now_ns, false when none is).
  v4l2::V4l2System* video_system = nullptr;
  std::string video_path;
  Opener camera_tracker;
  int camera_sensor = 0;
  std::function<bool(int64_t now_ns, TimedPose* out)> camera_poses;
  // Freehand ultrasound ([ultrasound]): the grabber's V4L2 node, and the probe's and the
  // reference's poses from a pose tracker's sensors or polled from a recording.
  v4l2::V4l2System* ultrasound_system = nullptr;
  std::string ultrasound_path;
  Opener ultrasound_tracker;
  int probe_sensor = 0, reference_sensor = -1;  // -1: the tracker is the reference frame
  std::function<bool(int64_t now_ns, TimedPose*out)> probe_poses, reference_poses;
  std::function<bool()> ultrasound_ended;  // a recording has played every frame
  std::shared_ptr<void> keep_alive;        // what the openers and the seam borrow
  std::shared_ptr<void> keep_alive_ultrasound;
};

struct SessionOptions {
  SessionDescription view;  // layout, size, head-tracked views
  ControlsDescription controls;
  std::optional<net::Endpoint> dose_engine;  // the dose link's peer, if the scene streams dose
  igtl::DoseVoxel dose_voxel = igtl::DoseVoxel::f32;
  bool dose_relative = false;     // streamed dose: surface values and contours are fractions of max
  std::vector<FrameSink*> sinks;  // written from a thread of their own, never the display's
  Window* window = nullptr;       // input and a sink (the display thread owns it)
  bool panel = true;              // the on-screen control panel over the window's frames
  double seconds = 0;             // stop after this long (0: no limit)
  uint64_t max_frames = 0;        // stop after this many frames presented (0: no limit)
  // Stop once every input device has ended (a script or recording played out) and the dose
  // has caught up with the last edit, plus settle_s.
  bool stop_when_inputs_end = false;
  double settle_s = 1.0;
  int threads = 0;  // render workers (0: one per core)
  FrameSettings moving, still;
  // Once still and refined, lattice rows cast per frame until every pixel has its own ray
  // (FrameRenderer::complete): the picture sharpens a band at a time and the session can move
  // between bands. 0: the refined frame stands.
  int complete_rows = 0;
  double max_fps = 0;  // 0: as fast as frames render
  bool quiet = false;
  // Called on the render and control threads when their start-up is over (steady = true) and
  // as they stop (false): tests arm allocation and lock traps here.
  std::function<void(const char* thread, bool steady)> realtime_hook;
  // Display thread, for every frame presented (tests).
  std::function<void(const struct SessionFrame&, const RgbImage&)> on_frame;
};

// What one presented frame shows and when its inputs happened (monotonic ns).
struct SessionFrame {
  uint64_t index = 0;
  int eye = -1;  // frame-sequential: 0 left, 1 right; else -1 (all eyes in the image)
  int64_t render_start_ns = 0, render_end_ns = 0, present_ns = 0;
  int64_t head_sample_ns = 0;   // newest head-pose sample the cameras used (0: none)
  int64_t video_frame_ns = 0;   // video see-through: the capture time of the background frame
  bool camera_tracked = false;  // ... and whether the camera's pose at that time was known
  int64_t input_ns = 0;         // newest control input the steering state holds (0: none)
  uint64_t steering_version = 0;
  uint32_t dose_revision = 0, dose_edits = 0;  // shown; newest edit id it includes
  bool dose_partial = false;  // the revision shown is still arriving (partial_dose)
  uint64_t ultrasound_publication = 0, ultrasound_frames = 0;  // the generation shown
  int dose_slices = 0, dose_slices_received = 0;
  bool link_up = false;      // the dose link, when the frame was rendered
  bool repeated = false;     // the last picture again with a fresh status line (nothing moved)
  int spacing = 1;           // final ray spacing (refinement level)
  bool every_pixel = false;  // every pixel of the picture has its own ray
  double gantry_deg = 0;     // the selected beam's, as drawn
  int selected_beam = 0;
  double camera_yaw_deg = 0, camera_distance_mm = 0;  // the orbit, as drawn
};

struct Percentiles {
  size_t count = 0;
  double p50 = 0, p90 = 0, p99 = 0, max = 0;
};
Percentiles percentiles(std::vector<double> samples);

struct SessionSummary {
  uint64_t frames = 0, renders_dropped = 0;
  double seconds = 0;
  Percentiles frame_ms;            // render start to render end
  Percentiles head_to_photon_ms;   // head-pose sample to frame presented
  Percentiles input_to_photon_ms;  // joystick report to the first frame showing its effect
  Percentiles dose_latency_ms;     // beam edit sent to the first frame showing its dose
  uint64_t dose_revisions_shown = 0, edits_sent = 0, edits_dropped = 0, link_connects = 0,
           link_drops = 0;
  // Frames the headless sinks wrote, and those they missed because every buffer waited: the
  // display never waits for them (PNG numbers keep the presented index, so gaps show).
  uint64_t sink_frames_written = 0, sink_frames_dropped = 0;
  std::string devices;     // one line per device: name, state, reports, losses
  std::string ultrasound;  // frames pasted and skipped, generations published, latency
  std::string text() const;
};

class InteractiveSession {
 public:
  // The scene is borrowed for the session's life; its render scene is copied and steered.
  InteractiveSession(LoadedScene& scene, SessionOptions options, SessionDevices devices);
  ~InteractiveSession();
  InteractiveSession(const InteractiveSession&) = delete;
  InteractiveSession& operator=(const InteractiveSession&) = delete;

  // Runs on the calling thread (the display) until a stop condition, the window is closed or
  // stop() is called from another thread. Throws InputError when a sink fails (the frames
  // already written stay).
  SessionSummary run();
  void stop();
  // A command as if typed in the window; from the display thread only (on_frame), the
  // ring's one producer. False when the ring is full.
  bool command(const ControlCommand& c);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vista
