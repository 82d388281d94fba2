// A fixed pool of threads that run one job at a time, started once and woken by atomics.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace vista {

// Workers wait on an atomic between jobs, so dispatching neither allocates nor takes a lock
// (the real-time rule for the render path). The caller's thread is worker 0.
class WorkerPool {
 public:
  explicit WorkerPool(int threads = 0);  // 0: one per hardware thread
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return int(workers_.size()) + 1; }

  // Runs job(worker) on every worker, the caller included, and returns when all are done.
  template <class Job>
  void run(Job& job) {
    dispatch([](void* j, int worker) { (*static_cast<Job*>(j))(worker); }, &job);
  }

 private:
  using Trampoline = void (*)(void*, int);
  void dispatch(Trampoline fn, void* job);
  void worker_loop(int worker);

  Trampoline fn_ = nullptr;
  void* job_ = nullptr;
  std::atomic<int> busy_{0};
  std::atomic<uint32_t> generation_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

// Part `part` of `parts` contiguous, near-equal slices of [0, n): [begin, end). Every split of
// a frame's rows among workers is this one, so a worker's part of one pass (the per-pixel
// bounds, the resampling, the resolve) covers the same rows as its part of the next.
struct Slice {
  int begin, end;
};
inline Slice slice_of(int n, int part, int parts) {
  return {int(int64_t(n) * part / parts), int(int64_t(n) * (part + 1) / parts)};
}
// The part whose slice of [0, n) holds i (0 <= i < n).
inline int part_holding(int i, int n, int parts) {
  for (int p = 0; p + 1 < parts; ++p)
    if (i < slice_of(n, p, parts).end) return p;
  return parts - 1;
}

// Runs body(k) for every k in [0, n), split among the pool's workers in contiguous runs (for
// work whose items are independent: slices, brick layers).
template <class Body>
void parallel_for(WorkerPool& pool, int n, Body&& body) {
  auto job = [&](int worker) {
    const Slice s = slice_of(n, worker, pool.threads());
    for (int k = s.begin; k < s.end; ++k) body(k);
  };
  pool.run(job);
}

}  // namespace vista
