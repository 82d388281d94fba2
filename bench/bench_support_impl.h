// Template definitions of bench_support.h.
#pragma once

#include <algorithm>
#include <chrono>

namespace vista::bench {

template <class F>
double median_seconds(int frames, F&& f) {
  f();
  std::vector<double> t;
  for (int i = 0; i < frames; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace vista::bench
