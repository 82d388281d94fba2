// The HID device thread.
#include "firmware-host/devices/hid_reader.h"

#include <array>
#include <chrono>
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
        for (int waited = 0; waited < options_.retry_ms && !stop_; waited += 20) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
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
    sink_.tick(*t, monotonic_ns());
  }
  if (t) sink_.closed();
}

}  // namespace vista::devices
