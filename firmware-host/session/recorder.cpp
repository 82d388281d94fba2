// The recorder: one thread per HID device into preallocated storage, the capture loop on the
// calling thread, files written when the time is up.
#include "firmware-host/session/recorder.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <optional>
#include <thread>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "core/rt/pose_history.h"
#include "drivers/hid/pose_tracker_report.h"
#include "drivers/v4l2/v4l2_capture.h"
#include "io/hid_recording.h"
#include "io/plus_sequence.h"

namespace vista {
namespace {

// One device's reports in a flat arena, so the recording thread does not allocate.
struct DeviceTape {
  std::unique_ptr<hid::HidTransport> transport;
  std::vector<uint8_t> arena;
  struct Event {
    int64_t t_ns;
    size_t offset, size;
  };
  std::vector<Event> events;
  std::atomic<bool> lost{false}, full{false};
};

}  // namespace

RecordSummary record_session(const RecordOptions& o) {
  auto say = [&](const std::string& m) {
    if (o.progress)
      o.progress(m);
    else
      std::fprintf(stderr, "%s\n", m.c_str());
  };
  std::vector<std::unique_ptr<DeviceTape>> tapes;
  int probe_index = -1;
  for (const std::string& path : o.hid_paths) {
    auto tape = std::make_unique<DeviceTape>();
    tape->transport = o.open_hid ? o.open_hid(path) : hid::open_hid(o.backend, path);
    tape->arena.reserve(o.max_events * 64);
    tape->events.reserve(o.max_events);
    if (path == o.probe_tracker) probe_index = int(tapes.size());
    say("recording " + path + " (" + tape->transport->info().name + ")");
    tapes.push_back(std::move(tape));
  }
  if (!o.probe_tracker.empty() && probe_index < 0) {
    throw InputError(o.probe_tracker, "the probe tracker must be one of the recorded HID devices");
  }
  std::optional<hid::PoseTrackerDecoder> probe_decoder;
  rt::PoseHistory probe_history(4096);
  if (probe_index >= 0) {
    const auto& t = *tapes[size_t(probe_index)]->transport;
    probe_decoder.emplace(hid::parse_report_descriptor(t.report_descriptor(), t.info().path),
                          t.info().path);
  }
  std::optional<v4l2::V4l2Capture> capture;
  if (!o.video.empty()) {
    capture.emplace(o.v4l2 ? *o.v4l2 : v4l2::kernel_v4l2(), o.video, v4l2::CaptureSettings{});
    say("recording " + o.video + " (" + capture->card() + ", " +
        v4l2::fourcc_name(capture->format().fourcc) + " " +
        std::to_string(capture->format().width) + "x" + std::to_string(capture->format().height) +
        ")");
  }

  const int64_t start = monotonic_ns();
  const int64_t end = start + int64_t(o.seconds * 1e9);
  // The devices run a little past the video so the last frames have a pose after them too.
  const int64_t hid_end = end + 150'000'000;
  std::vector<std::thread> threads;
  for (size_t d = 0; d < tapes.size(); ++d) {
    threads.emplace_back([&, d] {
      DeviceTape& tape = *tapes[d];
      uint8_t buf[4096];
      while (monotonic_ns() < hid_end) {
        const hid::HidRead r = tape.transport->read(buf, 20);
        if (r.status == hid::HidIo::lost || r.status == hid::HidIo::ended) {
          tape.lost = r.status == hid::HidIo::lost;
          return;
        }
        if (r.status != hid::HidIo::ok) continue;
        if (tape.events.size() == tape.events.capacity() ||
            tape.arena.size() + r.size > tape.arena.capacity()) {
          tape.full = true;
          return;
        }
        tape.events.push_back({r.t_ns, tape.arena.size(), r.size});
        tape.arena.insert(tape.arena.end(), buf, buf + r.size);
        if (int(d) == probe_index) {
          hid::PoseReport p;
          const auto s = probe_decoder->decode(std::span(buf, r.size), &p);
          if ((s == hid::PoseReportStatus::ok || s == hid::PoseReportStatus::not_seen) &&
              p.sensor == o.probe_sensor) {
            probe_history.push({r.t_ns, p.pose, s == hid::PoseReportStatus::ok});
          }
        }
      }
    });
  }

  RecordSummary summary;
  PlusSequence video;
  std::vector<int64_t> frame_times;
  if (capture) {
    const auto& f = capture->format();
    video.width = f.width;
    video.height = f.height;
    video.pixels.reserve(o.max_frames * size_t(f.width) * size_t(f.height));
    std::vector<uint8_t> grey(size_t(f.width) * size_t(f.height));
    int64_t next_report = start + 1'000'000'000;
    while (monotonic_ns() < end && frame_times.size() < o.max_frames) {
      const v4l2::CapturedFrame fr = capture->next(100);
      if (fr.status == v4l2::FrameStatus::lost) {
        say(o.video + ": lost; keeping the " + std::to_string(frame_times.size()) +
            " frames so far");
        break;
      }
      if (fr.status == v4l2::FrameStatus::error)
        say(o.video + ": " + std::strerror(fr.error) + "; going on");
      if (fr.status != v4l2::FrameStatus::ok) continue;
      if (capture->to_grey(fr, grey)) {
        video.pixels.insert(video.pixels.end(), grey.begin(), grey.end());
        frame_times.push_back(fr.t_ns);
      }
      capture->release(fr);
      if (monotonic_ns() > next_report) {
        say(std::to_string(frame_times.size()) + " frames, " + std::to_string(capture->dropped()) +
            " dropped");
        next_report += 1'000'000'000;
      }
    }
    summary.dropped_frames = capture->dropped();
  } else {
    while (monotonic_ns() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& t : threads) t.join();

  std::filesystem::create_directories(o.output);
  HidRecording rec;
  for (size_t d = 0; d < tapes.size(); ++d) {
    DeviceTape& tape = *tapes[d];
    const hid::HidDeviceInfo& info = tape.transport->info();
    HidRecordedDevice dev;
    dev.name = info.name;
    dev.phys = info.path;
    dev.bus = info.bus ? info.bus : 3;
    dev.vendor_id = info.vendor_id;
    dev.product_id = info.product_id;
    const auto desc = tape.transport->report_descriptor();
    dev.descriptor.assign(desc.begin(), desc.end());
    rec.devices.push_back(dev);
    for (const auto& e : tape.events) {
      rec.events.push_back(
          {int(d), std::max<int64_t>(0, e.t_ns - start),
           std::vector<uint8_t>(tape.arena.begin() + std::ptrdiff_t(e.offset),
                                tape.arena.begin() + std::ptrdiff_t(e.offset + e.size))});
    }
    summary.events.push_back(tape.events.size());
    if (tape.lost)
      say(info.path + ": was lost during the recording; its events until then are kept");
    if (tape.full)
      say(info.path + ": more than " + std::to_string(o.max_events) +
          " events; the rest were not kept");
  }
  if (!tapes.empty()) {
    std::stable_sort(
        rec.events.begin(), rec.events.end(),
        [](const HidRecordedEvent& a, const HidRecordedEvent& b) { return a.t_ns < b.t_ns; });
    summary.hid_file = o.output / "devices.hid";
    write_hid_recording(summary.hid_file.string(), rec);
  }
  if (capture && !frame_times.empty()) {
    for (int64_t t : frame_times) {
      PlusFrame f;
      f.timestamp_s = double(t - start) * 1e-9;
      if (probe_index >= 0) {
        Pose p;
        PlusTransform tr;
        tr.valid = probe_history.at(t, &p) == rt::PoseLookup::ok;
        if (tr.valid) {
          tr.matrix = matrix_from_pose(p);
        } else {
          ++summary.frames_without_pose;
        }
        f.transforms["ProbeToTracker"] = tr;
      }
      video.frames.push_back(f);
    }
    summary.frames = video.frames.size();
    summary.video_file = o.output / "video.igs.mha";
    write_plus_sequence(summary.video_file, video);
  }
  return summary;
}

}  // namespace vista
