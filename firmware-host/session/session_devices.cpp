// One opener per device source.
#include "firmware-host/session/session_devices.h"

#include <memory>

#include "core/error.h"
#include "drivers/hid/hid_devices.h"
#include "io/hid_recording.h"
#include "io/plus_sequence.h"
#include "mocks/fake_v4l2_device.h"
#include "mocks/hid_replay_transport.h"
#include "mocks/sequence_tracker.h"
#include "mocks/simulated_devices.h"

namespace vista {
namespace {

SessionDevices::Opener opener(const InputDeviceDescription& d, int64_t start_ns, bool head) {
  using S = InputDeviceDescription::Source;
  try {
    switch (d.source) {
      case S::none:
        return {};
      case S::script: {
        if (head) throw InputError(d.where, "a joystick script cannot drive a head tracker");
        auto script = std::make_shared<mocks::JoystickScript>(
            d.script.empty() ? mocks::read_joystick_script(d.path)
                             : mocks::parse_joystick_script(d.script, d.where + ": script"));
        return [script, start_ns]() -> std::unique_ptr<hid::HidTransport> {
          return std::make_unique<mocks::ScriptedJoystick>(*script, mocks::Pacing::recorded,
                                                           start_ns);
        };
      }
      case S::replay: {
        auto rec = std::make_shared<HidRecording>(read_hid_recording(d.path));
        if (d.device >= int(rec->devices.size()))
          throw InputError(d.where, d.path + " holds " + std::to_string(rec->devices.size()) +
                                        " devices; there is no device " + std::to_string(d.device));
        const int device = d.device;
        return [rec, device, start_ns]() -> std::unique_ptr<hid::HidTransport> {
          return std::make_unique<mocks::HidReplayTransport>(*rec, device, mocks::Pacing::recorded,
                                                             start_ns);
        };
      }
      case S::simulated:
        if (!head)
          throw InputError(d.where, "only the head tracker is simulated; joysticks play scripts");
        return [start_ns]() -> std::unique_ptr<hid::HidTransport> {
          return std::make_unique<mocks::SimulatedHeadTracker>(mocks::HeadMotion{},
                                                               mocks::Pacing::recorded, start_ns);
        };
      case S::hidraw:
      case S::libusb: {
        const hid::HidBackend backend =
            d.source == S::hidraw ? hid::HidBackend::hidraw : hid::HidBackend::libusb;
        const std::string path = d.path;
        return [backend, path]() { return hid::open_hid(backend, path); };
      }
    }
  } catch (const InputError& e) {
    throw InputError(d.where, e.what());
  }
  return {};
}

}  // namespace

SessionDevices session_devices(const SessionDescription& s, int64_t start_ns,
                               const UltrasoundSetup* us) {
  SessionDevices d;
  d.joystick = opener(s.joystick, start_ns, false);
  d.six_dof = opener(s.six_dof, start_ns, false);
  d.head_tracker = opener(s.head_tracker, start_ns, true);
  using V = SessionDescription::Video::Source;
  if (s.video.source == V::sequence) {
    // The sequence's frames through the fake V4L2 device and its own poses on the same clock.
    struct Recorded {
      PlusSequence sequence;
      std::unique_ptr<mocks::FakeV4l2Device> camera;
      std::unique_ptr<mocks::SequenceTracker> poses;
    };
    auto r = std::make_shared<Recorded>();
    try {
      r->sequence = read_plus_sequence(s.video.path);
      r->camera = std::make_unique<mocks::FakeV4l2Device>(r->sequence, "/dev/video-sequence",
                                                          mocks::Pacing::recorded, start_ns);
      r->poses = std::make_unique<mocks::SequenceTracker>(r->sequence, s.video.tool, start_ns);
    } catch (const InputError& e) {
      throw InputError(s.video.where, e.what());
    }
    d.video_system = r->camera.get();
    d.video_path = "/dev/video-sequence";
    mocks::SequenceTracker* poses = r->poses.get();
    d.camera_poses = [poses](int64_t now, TimedPose* out) { return poses->next(now, out); };
    d.keep_alive = r;
  } else if (s.video.source == V::v4l2) {
    d.video_system = &v4l2::kernel_v4l2();
    d.video_path = s.video.path;
    d.camera_tracker = opener(s.camera_tracker, start_ns, true);
    d.camera_sensor = s.video.sensor;
  }
  // (A PlusServer source needs no device here: the session connects to it.)
  if (us && us->sequence) {
    // The sweep's frames and its probe and reference poses, all on one clock.
    struct Recorded {
      std::shared_ptr<const PlusSequence> sequence;
      std::unique_ptr<mocks::FakeV4l2Device> grabber;
      std::unique_ptr<mocks::SequenceTracker> probe, reference;
    };
    auto r = std::make_shared<Recorded>();
    const UltrasoundDescription& u = us->description;
    try {
      r->sequence = us->sequence;
      r->grabber = std::make_unique<mocks::FakeV4l2Device>(*r->sequence, "/dev/video-ultrasound",
                                                           mocks::Pacing::recorded, start_ns);
      r->probe = std::make_unique<mocks::SequenceTracker>(*r->sequence, u.probe_tool, start_ns);
      bool has_reference = false;
      for (const PlusFrame& f : r->sequence->frames)
        has_reference = has_reference || f.transforms.count(u.reference_tool) > 0;
      if (!u.reference_tool.empty() && has_reference)
        r->reference =
            std::make_unique<mocks::SequenceTracker>(*r->sequence, u.reference_tool, start_ns);
    } catch (const InputError& e) {
      throw InputError(u.where, e.what());
    }
    d.ultrasound_system = r->grabber.get();
    d.ultrasound_path = "/dev/video-ultrasound";
    mocks::SequenceTracker* probe = r->probe.get();
    d.probe_poses = [probe](int64_t now, TimedPose* out) { return probe->next(now, out); };
    if (mocks::SequenceTracker* ref = r->reference.get())
      d.reference_poses = [ref](int64_t now, TimedPose* out) { return ref->next(now, out); };
    mocks::FakeV4l2Device* grabber = r->grabber.get();
    const size_t frames = r->sequence->frames.size();
    d.ultrasound_ended = [grabber, frames] { return grabber->frames_played() >= frames; };
    d.keep_alive_ultrasound = r;
  } else if (us && us->description.source == UltrasoundDescription::Source::v4l2) {
    d.ultrasound_system = &v4l2::kernel_v4l2();
    d.ultrasound_path = us->description.path;
    d.ultrasound_tracker = opener(us->description.tracker, start_ns, true);
    d.probe_sensor = us->description.probe_sensor;
    d.reference_sensor = us->description.reference_sensor;
  }
  return d;
}

}  // namespace vista
