// Deterministic parallel loops. Work is split into fixed contiguous chunks and every index writes
// only its own outputs, so results are bit-identical for any thread count. Reductions that need a
// fixed order must be done afterwards, serially, over per-index results.
#pragma once
#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

namespace rb {

// threads <= 0 means "all hardware threads".
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  unsigned h = std::thread::hardware_concurrency();
  return h == 0 ? 1 : static_cast<int>(h);
}

// Calls fn(i) for i in [begin, end). Small ranges run serially (thread start-up would dominate).
template <class Fn>
void parallel_for(int64_t begin, int64_t end, int threads, Fn&& fn, int64_t min_per_thread = 4096) {
  int64_t n = end - begin;
  if (n <= 0) return;
  int t = std::min<int64_t>(resolve_threads(threads), std::max<int64_t>(1, n / min_per_thread));
  if (t <= 1) {
    for (int64_t i = begin; i < end; ++i) fn(i);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  int64_t chunk = (n + t - 1) / t;
  for (int k = 1; k < t; ++k) {
    int64_t b = begin + k * chunk, e = std::min(end, b + chunk);
    if (b >= e) break;
    pool.emplace_back([b, e, &fn] {
      for (int64_t i = b; i < e; ++i) fn(i);
    });
  }
  for (int64_t i = begin; i < std::min(end, begin + chunk); ++i) fn(i);
  for (auto& th : pool) th.join();
}

}  // namespace rb
