// uhid devices for the kernel tier (Documentation/hid/uhid.rst).
#include "tests/kernel/uhid_device.h"

#include <fcntl.h>
#include <linux/uhid.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace vista::kernel_tier {
namespace {

void write_event(int fd, const uhid_event& ev) {
  if (::write(fd, &ev, sizeof ev) != ssize_t(sizeof ev)) {
    throw std::runtime_error(std::string("write /dev/uhid: ") + std::strerror(errno));
  }
}

}  // namespace

UhidDevice::UhidDevice(const std::string& name, uint16_t vendor, uint16_t product,
                       std::span<const uint8_t> descriptor)
    : name_(name) {
  fd_ = ::open("/dev/uhid", O_RDWR | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(std::string("/dev/uhid: ") + std::strerror(errno));
  uhid_event ev{};
  ev.type = UHID_CREATE2;
  std::snprintf(reinterpret_cast<char*>(ev.u.create2.name), sizeof ev.u.create2.name, "%s",
                name.c_str());
  std::snprintf(reinterpret_cast<char*>(ev.u.create2.uniq), sizeof ev.u.create2.uniq, "%s-serial",
                name.c_str());
  ev.u.create2.rd_size = uint16_t(descriptor.size());
  ev.u.create2.bus = 0x03;  // BUS_USB
  ev.u.create2.vendor = vendor;
  ev.u.create2.product = product;
  std::memcpy(ev.u.create2.rd_data, descriptor.data(), descriptor.size());
  write_event(fd_, ev);
  pump_ = std::thread([this] { pump(); });
}

UhidDevice::~UhidDevice() {
  destroy();
  stop_ = true;
  if (pump_.joinable()) pump_.join();
  if (fd_ >= 0) ::close(fd_);
}

void UhidDevice::destroy() {
  if (fd_ < 0) return;
  uhid_event ev{};
  ev.type = UHID_DESTROY;
  (void)::write(fd_, &ev, sizeof ev);
}

void UhidDevice::pump() {
  while (!stop_) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    uhid_event ev{};
    if (::read(fd_, &ev, sizeof ev) <= 0) continue;
    switch (ev.type) {
      case UHID_OPEN:
        open_ = true;
        break;
      case UHID_CLOSE:
        open_ = false;
        break;
      case UHID_SET_REPORT: {
        {
          std::lock_guard lock(mutex_);
          std::vector<uint8_t> f(ev.u.set_report.data, ev.u.set_report.data + ev.u.set_report.size);
          // hidraw passes the report ID as the first data byte already.
          features_.push_back(std::move(f));
        }
        uhid_event reply{};
        reply.type = UHID_SET_REPORT_REPLY;
        reply.u.set_report_reply.id = ev.u.set_report.id;
        reply.u.set_report_reply.err = 0;
        (void)::write(fd_, &reply, sizeof reply);
        break;
      }
      case UHID_GET_REPORT: {
        uhid_event reply{};
        reply.type = UHID_GET_REPORT_REPLY;
        reply.u.get_report_reply.id = ev.u.get_report.id;
        reply.u.get_report_reply.err = EIO;  // nothing to answer with
        (void)::write(fd_, &reply, sizeof reply);
        break;
      }
      default:
        break;
    }
  }
}

std::string find_hidraw_by_name(const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/sys/class/hidraw", ec)) {
    std::ifstream uevent(e.path() / "device" / "uevent");
    std::string line;
    while (std::getline(uevent, line)) {
      if (line == "HID_NAME=" + name) {
        const std::string node = "/dev/" + e.path().filename().string();
        if (fs::exists(node)) return node;
      }
    }
  }
  return {};
}

std::string UhidDevice::wait_for_hidraw(int timeout_ms) const {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  do {
    const std::string node = find_hidraw_by_name(name_);
    if (!node.empty()) return node;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < until);
  return {};
}

bool UhidDevice::wait_open(int timeout_ms) const {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!open_ && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return open_;
}

void UhidDevice::send_input(std::span<const uint8_t> report) {
  uhid_event ev{};
  ev.type = UHID_INPUT2;
  ev.u.input2.size = uint16_t(report.size());
  std::memcpy(ev.u.input2.data, report.data(), report.size());
  write_event(fd_, ev);
}

std::vector<std::vector<uint8_t>> UhidDevice::features_received() const {
  std::lock_guard lock(mutex_);
  return features_;
}

}  // namespace vista::kernel_tier
