// The seam under the V4L2 capture driver: the system calls it makes on a video node, so a fake
// device (mocks/) can stand in for the kernel without any change to the driver.
#pragma once

#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace vista::v4l2 {

// Each call returns what the system call returns and sets errno the same way.
class V4l2System {
 public:
  virtual ~V4l2System() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* address, size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t count, int timeout_ms) = 0;
};

// The real kernel.
V4l2System& kernel_v4l2();

}  // namespace vista::v4l2
