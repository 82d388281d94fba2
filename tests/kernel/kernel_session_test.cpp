// Kernel tier, the interactive session: a joystick made through uhid steers a beam through
// hidraw; it is unplugged (the uhid device destroyed) and plugged in again mid-session, and the
// session goes on rendering throughout and is steered by it again once it is back.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/hid_devices.h"
#include "firmware-host/session/interactive_session.h"
#include "io/scene_file.h"
#include "mocks/reference_descriptors.h"
#include "tests/kernel/uhid_device.h"

namespace vista::kernel_tier {
namespace {

constexpr const char* kName = "vista-session-stick";
constexpr const char* kScene = R"(
title = "kernel-tier session"
legend = false
[[beam]]
name = "A"
isocentre = [0.0, 0.0, 0.0]
gantry = 0
jaws = [-20, 20, -20, 20]
[camera]
eye = [0.0, -1500.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
)";

TEST(KernelSession, JoystickUnpluggedAndPluggedBackMidSession) {
  if (access("/dev/uhid", R_OK | W_OK) != 0)
    GTEST_SKIP() << "no /dev/uhid: run through run_kernel_tier.sh";
  LoadedScene scene = load_scene(parse_scene(kScene, "kernel_session.toml"));
  // The stick held hard right, as an Extreme 3D Pro reports it, from a feeder thread.
  const hid::AxisDevice codec(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  hid::AxisState held;
  held.raw[int(hid::Axis::x)] = 1023;
  held.raw[int(hid::Axis::y)] = 512;
  held.raw[int(hid::Axis::rz)] = 128;
  held.raw[int(hid::Axis::slider)] = 128;
  std::array<uint8_t, 64> report{};
  const size_t size = codec.encode(held, 0, report);
  ASSERT_GT(size, 0u);
  std::mutex mutex;
  std::unique_ptr<UhidDevice> stick;
  auto plug = [&] {
    auto d =
        std::make_unique<UhidDevice>(kName, 0x1209, 0xC215, mocks::extreme_3d_pro_descriptor());
    ASSERT_FALSE(d->wait_for_hidraw(5000).empty());
    std::lock_guard<std::mutex> lock(mutex);
    stick = std::move(d);
  };
  plug();
  std::atomic<bool> feeding{true};
  std::thread feeder([&] {
    while (feeding) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stick) stick->send_input(std::span(report.data(), size));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(8));
    }
  });

  SessionOptions o;
  o.view.width = 64;
  o.view.height = 64;
  o.controls = default_controls();
  o.quiet = true;
  o.seconds = 120;
  SessionDevices devices;
  devices.joystick = []() -> std::unique_ptr<hid::HidTransport> {
    const std::string node = find_hidraw_by_name(kName);
    if (node.empty()) throw InputError(kName, "not plugged in");
    return hid::open_hid(hid::HidBackend::hidraw, node);
  };
  std::atomic<double> gantry{0};
  std::atomic<uint64_t> frames{0};
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
    gantry = f.gantry_deg;
    ++frames;
  };
  InteractiveSession session(scene, o, devices);
  auto turned_from = [&](double from) { return std::fmod(gantry - from + 360.0, 360.0); };
  uint64_t frames_unplugged = 0;
  double moved_after_replug = 0;
  std::thread director([&] {
    auto wait_for = [&](auto cond, int ms) {
      const int64_t end = monotonic_ns() + int64_t(ms) * 1'000'000;
      while (!cond() && monotonic_ns() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      return cond();
    };
    if (!wait_for([&] { return turned_from(0) > 5.0; }, 30000)) return session.stop();
    {
      std::lock_guard<std::mutex> lock(mutex);
      stick->destroy();  // unplugged
      stick.reset();
    }
    const uint64_t at_unplug = frames;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    frames_unplugged = frames - at_unplug;
    const double before = gantry;
    plug();
    wait_for([&] { return turned_from(before) > 5.0; }, 30000);
    moved_after_replug = turned_from(before);
    session.stop();
  });
  const SessionSummary sum = session.run();
  director.join();
  feeding = false;
  feeder.join();
  EXPECT_GT(frames_unplugged, 3u) << "the session stopped rendering while the stick was away";
  EXPECT_NE(sum.devices.find("lost 1 times"), std::string::npos) << sum.devices;
  EXPECT_GT(moved_after_replug, 5.0) << "the replugged stick does not steer";
}

}  // namespace
}  // namespace vista::kernel_tier
