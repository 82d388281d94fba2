// Allocation and mutex traps (see allocation_trap.h).
#include "tests/support/allocation_trap.h"

#include <dlfcn.h>
#include <pthread.h>

#include <cstdlib>
#include <new>

namespace vista::test {
std::atomic<bool> allocation_trap_armed{false};
std::atomic<long> allocation_count{0};
namespace {
thread_local bool mutex_trap_armed = false;
thread_local long thread_mutex_locks = 0;
thread_local bool thread_alloc_armed = false;
thread_local long thread_allocations = 0;
}  // namespace

void count_allocation() {
  if (allocation_trap_armed.load(std::memory_order_relaxed)) allocation_count.fetch_add(1);
  if (thread_alloc_armed) ++thread_allocations;
}

void arm_this_thread() {
  thread_allocations = 0;
  thread_alloc_armed = true;
  mutex_trap_armed = true;
  thread_mutex_locks = 0;
}

ThreadTrapCounts disarm_this_thread() {
  thread_alloc_armed = false;
  mutex_trap_armed = false;
  return {thread_allocations, thread_mutex_locks};
}

long mutex_locks_on_this_thread() {
  return thread_mutex_locks;
}

RealtimeTraps::RealtimeTraps() : locks_at_start_(thread_mutex_locks) {
  allocation_count = 0;
  mutex_trap_armed = true;
  allocation_trap_armed = true;
}
RealtimeTraps::~RealtimeTraps() {
  allocation_trap_armed = false;
  mutex_trap_armed = false;
}
long RealtimeTraps::allocations() const {
  return allocation_count.load();
}
long RealtimeTraps::mutex_locks() const {
  return thread_mutex_locks - locks_at_start_;
}

}  // namespace vista::test

void* operator new(std::size_t n) {
  vista::test::count_allocation();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

// std::mutex and hidapi-libusb's queue both lock through here.
extern "C" int pthread_mutex_lock(pthread_mutex_t* m) {
  using Lock = int (*)(pthread_mutex_t*);
  static const Lock real = reinterpret_cast<Lock>(dlsym(RTLD_NEXT, "pthread_mutex_lock"));
  if (vista::test::mutex_trap_armed) ++vista::test::thread_mutex_locks;
  return real(m);
}
