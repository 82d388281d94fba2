// The real-time traps for the realtime_tests binary: a replaced global operator new that
// counts allocations while armed (on any thread), and an interposed pthread_mutex_lock that
// counts locks taken by the armed thread.
#pragma once

#include <atomic>

namespace vista::test {

extern std::atomic<bool> allocation_trap_armed;
extern std::atomic<long> allocation_count;
long mutex_locks_on_this_thread();
void count_allocation();  // operator new's hook

// Arms both traps for its lifetime on the calling thread.
class RealtimeTraps {
 public:
  RealtimeTraps();
  ~RealtimeTraps();
  long allocations() const;
  long mutex_locks() const;

 private:
  long locks_at_start_;
};

// Per-thread traps for threads the test does not run itself (a session's render and control
// threads, armed from its real-time hook): only allocations and locks on the armed thread count.
void arm_this_thread();
struct ThreadTrapCounts {
  long allocations = 0, mutex_locks = 0;
};
ThreadTrapCounts disarm_this_thread();

// One thread's traps as a session's realtime_hook reports them: armed when the thread says it
// is steady, read back as it stops.
struct ThreadTrapRecord {
  std::atomic<bool> armed{false}, disarmed{false};
  std::atomic<long> allocations{-1}, locks{-1};
  void hook(bool steady) {
    if (steady) {
      armed = true;
      arm_this_thread();
    } else {
      const ThreadTrapCounts c = disarm_this_thread();
      allocations = c.allocations;
      locks = c.mutex_locks;
      disarmed = true;
    }
  }
};

}  // namespace vista::test
