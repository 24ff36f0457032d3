// Per-call latency measurement for lspi_bench: every call is timed on its own with
// std::chrono::steady_clock, latencies go into a preallocated vector, and the summary is
// min / p50 / p99 / max / mean in microseconds.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace lspi_bench {

using Clock = std::chrono::steady_clock;

// Keeps a value (and everything memory holds) alive for the optimiser.
template <class T>
inline void keep(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}
inline void clobber() { asm volatile("" : : : "memory"); }

struct Summary {
  std::size_t reps = 0;
  double min_us = 0, p50_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
};

// Nearest-rank percentiles of `ns` (sorted in place).
inline Summary summarise(std::vector<double>& ns) {
  Summary s;
  s.reps = ns.size();
  if (ns.empty()) return s;
  std::sort(ns.begin(), ns.end());
  auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ns.size())));
    return ns[std::min(ns.size() - 1, k == 0 ? 0 : k - 1)] * 1e-3;
  };
  double sum = 0;
  for (double v : ns) sum += v;
  s.min_us = ns.front() * 1e-3;
  s.p50_us = rank(0.50);
  s.p99_us = rank(0.99);
  s.max_us = ns.back() * 1e-3;
  s.mean_us = sum / static_cast<double>(ns.size()) * 1e-3;
  return s;
}

// How many calls to time: enough to fill `budget_s`, between min_reps and max_reps, rounded up to
// a multiple of `multiple` (a learning step is timed over whole K_theta cycles).
struct Plan {
  double budget_s = 0.25;
  std::size_t min_reps = 30;
  std::size_t max_reps = 20000;
  double warmup_s = 0.02;
  std::size_t min_warmup = 3;
};

class Timer {
 public:
  explicit Timer(const Plan& plan) : plan_(plan) { samples_.reserve(plan.max_reps + 64); }

  // Times op(i) for i = 0, 1, ...; setup(i) runs before each call, untimed. Returns the summary;
  // raw (unsorted) latencies of the last run stay available through last() until the next run.
  template <class Setup, class Op>
  Summary run(Setup&& setup, Op&& op, std::size_t multiple = 1, std::size_t max_reps = 0) {
    // Warm-up, also used to estimate the cost of one call.
    std::size_t i = 0;
    double warm_ns = 0;
    const auto warm_start = Clock::now();
    while (i < plan_.min_warmup ||
           std::chrono::duration<double>(Clock::now() - warm_start).count() < plan_.warmup_s) {
      setup(i);
      const auto t0 = Clock::now();
      op(i);
      const auto t1 = Clock::now();
      warm_ns += std::chrono::duration<double, std::nano>(t1 - t0).count();
      ++i;
      if (i >= 100000) break;
    }
    warm_count_ = i;
    const double per_call_s = std::max(warm_ns / static_cast<double>(i), 1.0) * 1e-9;
    std::size_t cap = max_reps ? std::min(max_reps, plan_.max_reps) : plan_.max_reps;
    auto reps = static_cast<std::size_t>(plan_.budget_s / per_call_s);
    reps = std::clamp(reps, std::min(plan_.min_reps, cap), cap);
    if (multiple > 1) reps = (reps + multiple - 1) / multiple * multiple;
    samples_.resize(reps);
    raw_.resize(reps);
    for (std::size_t r = 0; r < reps; ++r, ++i) {
      setup(i);
      const auto t0 = Clock::now();
      op(i);
      const auto t1 = Clock::now();
      samples_[r] = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
    raw_ = samples_;
    return summarise(samples_);
  }

  template <class Op>
  Summary run(Op&& op, std::size_t multiple = 1, std::size_t max_reps = 0) {
    return run([](std::size_t) {}, op, multiple, max_reps);
  }

  const std::vector<double>& last() const { return raw_; }
  // Number of warm-up calls of the last run: timed call r was op(warmup_calls() + r).
  std::size_t warmup_calls() const { return warm_count_; }

 private:
  Plan plan_;
  std::vector<double> samples_;
  std::vector<double> raw_;
  std::size_t warm_count_ = 0;
};

// Cost of the two clock reads around an empty call.
inline Summary timer_overhead(std::size_t reps = 100000) {
  std::vector<double> ns(reps);
  for (std::size_t r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    clobber();
    const auto t1 = Clock::now();
    ns[r] = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  return summarise(ns);
}

}  // namespace lspi_bench
