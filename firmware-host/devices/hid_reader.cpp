// The HID device thread.
#include "firmware-host/devices/hid_reader.h"

#include <unistd.h>
#include <array>
#include <chrono>

#include <algorithm>
#include <cstdio>

#include "core/error.h"
#include "core/monotonic_clock.h"

namespace vista::devices {

const char* device_state_name(DeviceState s) {
  switch (s) {
    case DeviceState::absent:
      return "absent";
    case DeviceState::running:
      return "running";
    case DeviceState::lost:
      return "lost";
    case DeviceState::ended:
      return "ended";
  }
  return "?";
}

HidReader::HidReader(HidReaderOptions options, HidReportSink& sink)
    : options_(std::move(options)), sink_(sink) {}

HidReader::~HidReader() {
  stop();
}

void HidReader::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void HidReader::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void HidReader::say(const std::string& message) const {
  if (!options_.quiet) std::fprintf(stderr, "%s: %s\n", options_.name.c_str(), message.c_str());
}

void HidReader::note_bad_reports(const hid::HidTransport& t, int64_t now_ns) {
  const uint64_t bad = sink_.bad_reports();
  if (bad == bad_logged_ || now_ns - bad_logged_at_ < 1'000'000'000) return;
  char line[256];
  const int n = std::snprintf(line, sizeof line,
                              "%s: %s: %llu malformed report%s dropped (%s); the device goes on\n",
                              options_.name.c_str(), t.info().path.c_str(),
                              static_cast<unsigned long long>(bad - bad_logged_),
                              bad - bad_logged_ == 1 ? "" : "s", sink_.last_problem());
  // write(2) rather than stdio, whose stream lock this thread may not take.
  if (!options_.quiet && n > 0) (void)!::write(2, line, size_t(std::min(n, int(sizeof line) - 1)));
  bad_logged_ = bad;
  bad_logged_at_ = now_ns;
}

void HidReader::wait_for_device() {
  for (int waited = 0; waited < options_.retry_ms && !stop_; waited += 20) {
    if (options_.hotplug) {
      usb::HotplugEvent e;
      if (options_.hotplug->next(&e, 20) && e.kind == usb::HotplugEvent::Kind::arrived) {
        // udev may still be setting the node's permissions: a short grace before opening.
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return;
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

void HidReader::run() {
  std::array<uint8_t, 4096> buffer{};  // hidraw's largest report
  std::unique_ptr<hid::HidTransport> t;
  std::string last_failure;
  while (!stop_) {
    if (!t) {
      // Opening (and the messages about it) happens only while the device is absent or lost,
      // never in the steady state.
      try {
        t = options_.open();
        sink_.opened(*t);
        counters_.opens.fetch_add(1);
        if (state_ != DeviceState::absent || counters_.opens > 1)
          say(t->info().path + ": back");
        else
          say(t->info().path + ": open");
        state_ = DeviceState::running;
        last_failure.clear();
      } catch (const InputError& e) {
        t.reset();
        counters_.failed_opens.fetch_add(1);
        if (e.what() != last_failure)
          say(std::string("not available (") + e.what() + "); retrying");
        last_failure = e.what();
        wait_for_device();
        continue;
      }
    }
    const hid::HidRead r = t->read(buffer, options_.read_timeout_ms);
    switch (r.status) {
      case hid::HidIo::ok:
        counters_.reports.fetch_add(1, std::memory_order_relaxed);
        sink_.report(std::span(buffer.data(), r.size), r.t_ns);
        break;
      case hid::HidIo::timeout:
        break;
      case hid::HidIo::error:
        say(t->info().path + ": read failed: " + t->last_error());
        break;
      case hid::HidIo::lost:
        say(t->info().path + ": lost; the session goes on and it is picked up when it returns");
        counters_.losses.fetch_add(1);
        state_ = DeviceState::lost;
        sink_.closed();
        t.reset();
        continue;
      case hid::HidIo::ended:
        state_ = DeviceState::ended;
        sink_.closed();
        return;
    }
    const int64_t now = monotonic_ns();
    sink_.tick(*t, now);
    note_bad_reports(*t, now);
  }
  if (t) sink_.closed();
}

}  // namespace vista::devices
