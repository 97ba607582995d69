// Deterministic parallel loops. Work is split into fixed contiguous chunks and every index writes
// only its own outputs, so results are bit-identical for any thread count. Reductions that need a
// fixed order must be done afterwards, serially, over per-index results.
#pragma once
#include <algorithm>
#include <cstdint>
#include <exception>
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
// An exception thrown by fn in any chunk is rethrown on the calling thread after every worker has
// joined (an exception escaping a std::thread would terminate the process); when several chunks
// throw, the one of the lowest chunk wins, so the error does not depend on scheduling.
template <class Fn>
void parallel_for(int64_t begin, int64_t end, int threads, Fn&& fn, int64_t min_per_thread = 4096) {
  int64_t n = end - begin;
  if (n <= 0) return;
  int t = std::min<int64_t>(resolve_threads(threads), std::max<int64_t>(1, n / min_per_thread));
  if (t <= 1) {
    for (int64_t i = begin; i < end; ++i) fn(i);
    return;
  }
  int64_t chunk = (n + t - 1) / t;
  std::vector<std::exception_ptr> errors(t);
  auto run_chunk = [&](int k) {
    int64_t b = begin + k * chunk, e = std::min(end, b + chunk);
    try {
      for (int64_t i = b; i < e; ++i) fn(i);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  for (int k = 1; k < t; ++k) {
    if (begin + k * chunk >= end) break;
    pool.emplace_back(run_chunk, k);
  }
  run_chunk(0);
  for (auto& th : pool) th.join();
  for (auto& err : errors)
    if (err) std::rethrow_exception(err);
}

}  // namespace rb
