// Wake-up and completion through atomic wait/notify.
#include "core/rt/worker_pool.h"

#include <algorithm>

namespace vista {

WorkerPool::WorkerPool(int threads) {
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

WorkerPool::~WorkerPool() {
  stop_.store(true);
  generation_.fetch_add(1);
  generation_.notify_all();
  for (auto& w : workers_) w.join();
}

void WorkerPool::worker_loop(int worker) {
  uint32_t seen = 0;
  for (;;) {
    generation_.wait(seen);
    seen = generation_.load();
    if (stop_.load()) return;
    fn_(job_, worker);
    if (busy_.fetch_sub(1) == 1) busy_.notify_all();
  }
}

void WorkerPool::dispatch(Trampoline fn, void* job) {
  fn_ = fn;
  job_ = job;
  busy_.store(int(workers_.size()));
  generation_.fetch_add(1);  // publishes fn_ and job_ to the workers
  generation_.notify_all();
  fn(job, 0);
  for (int b = busy_.load(); b != 0; b = busy_.load()) busy_.wait(b);
}

}  // namespace vista
