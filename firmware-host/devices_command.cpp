// `vista devices` and `vista record`.
#include "firmware-host/devices_command.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "drivers/hid/hid_devices.h"
#include "drivers/hid/known_devices.h"

namespace vista {
namespace {

void list_hid(std::FILE* out, hid::HidBackend backend) {
  std::vector<hid::HidEnumerated> found;
  try {
    found = hid::enumerate_hid(backend);
  } catch (const InputError& e) {
    std::fprintf(out, "  (%s: %s)\n", hid::hid_backend_name(backend), e.what());
    return;
  }
  if (found.empty()) std::fprintf(out, "  none through %s\n", hid::hid_backend_name(backend));
  std::string last;
  for (const auto& e : found) {
    if (e.info.path == last) continue;  // hidapi lists a node once per top-level collection
    last = e.info.path;
    std::string kind = "?";
    std::string detail;
    try {
      auto t = hid::open_hid(backend, e.info.path);
      const auto d = t->report_descriptor();
      kind = hid::device_kind_name(hid::device_kind(e.info.vendor_id, e.info.product_id, d));
      detail = ", descriptor " + std::to_string(d.size()) + " bytes";
    } catch (const InputError& err) {
      detail = std::string(" (cannot open: ") + err.what() + ")";
    }
    const hid::KnownDevice* known = hid::find_known_device(e.info.vendor_id, e.info.product_id);
    std::fprintf(out, "  %-20s %04x:%04x  %-18s %s%s\n", e.info.path.c_str(), e.info.vendor_id,
                 e.info.product_id, kind.c_str(), known ? known->name : e.info.name.c_str(),
                 detail.c_str());
  }
}

}  // namespace

int run_devices(std::FILE* out) {
  std::fprintf(out, "HID devices (hidraw):\n");
  list_hid(out, hid::HidBackend::hidraw);
  std::fprintf(out, "USB HID interfaces (libusb):\n");
  list_hid(out, hid::HidBackend::libusb);
  std::fprintf(out, "V4L2 capture devices:\n");
  int captures = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("video", 0) != 0) continue;
    const int fd = ::open(e.path().c_str(), O_RDWR | O_NONBLOCK);
    if (fd < 0) continue;
    v4l2_capability cap{};
    if (ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0) {
      const uint32_t caps =
          (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
      if (caps & V4L2_CAP_VIDEO_CAPTURE) {
        std::fprintf(out, "  %-20s %s (%s)%s\n", e.path().c_str(),
                     reinterpret_cast<char*>(cap.card), reinterpret_cast<char*>(cap.driver),
                     (caps & V4L2_CAP_STREAMING) ? "" : " no streaming");
        ++captures;
      }
    }
    ::close(fd);
  }
  if (captures == 0) std::fprintf(out, "  none\n");
  std::fprintf(out, "Known devices (docs/devices.md):\n");
  for (const hid::KnownDevice& k : hid::known_devices()) {
    std::fprintf(out, "  %04x:%04x  %-18s %s\n", k.vendor_id, k.product_id,
                 hid::device_kind_name(k.kind), k.name);
  }
  return 0;
}

int run_record(const RecordOptions& options) {
  if (options.hid_paths.empty() && options.video.empty()) {
    throw InputError("vista record",
                     "nothing to record: give --hid and/or --video (see `vista devices`)");
  }
  const RecordSummary s = record_session(options);
  for (size_t d = 0; d < s.events.size(); ++d) {
    std::printf("%s: %zu reports\n", options.hid_paths[d].c_str(), s.events[d]);
  }
  if (!s.hid_file.empty()) std::printf("wrote %s (hid-recorder format)\n", s.hid_file.c_str());
  if (!s.video_file.empty()) {
    std::printf("wrote %s: %zu frames, %zu dropped by the driver, %zu without a probe pose\n",
                s.video_file.c_str(), s.frames, s.dropped_frames, s.frames_without_pose);
  }
  return 0;
}

}  // namespace vista
