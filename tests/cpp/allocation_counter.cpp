#include "allocation_counter.hpp"

#include <Eigen/Core>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {
std::atomic<long long> g_news{0};
// Allocations still allowed while a FailAllocationsAfter is alive; -1 when none is.
std::atomic<long long> g_budget{-1};
std::atomic<long long> g_refused{0};

// True if this allocation must fail (a FailAllocationsAfter is alive and its budget is spent).
bool refuse_allocation() noexcept {
  long long left = g_budget.load();
  while (left >= 0) {
    if (left == 0) {
      ++g_refused;
      return true;
    }
    if (g_budget.compare_exchange_weak(left, left - 1)) return false;
  }
  return false;
}
}  // namespace

namespace lspi_test {
long long heap_allocations() noexcept { return g_news.load(); }

FailAllocationsAfter::FailAllocationsAfter(long long allowed) {
  g_refused = 0;
  g_budget = allowed < 0 ? 0 : allowed;
  Eigen::internal::set_is_malloc_allowed(false);  // every Eigen allocation now asks eigen_assert
}

FailAllocationsAfter::~FailAllocationsAfter() {
  Eigen::internal::set_is_malloc_allowed(true);
  g_budget = -1;
}

long long FailAllocationsAfter::refused() const noexcept { return g_refused.load(); }

void eigen_assert_failed(const char* condition, const char* file, int line) {
  if (std::strstr(condition, "heap allocation is forbidden") != nullptr && g_budget.load() >= 0) {
    if (refuse_allocation()) throw std::bad_alloc();
    return;  // within the budget: Eigen goes on to allocate
  }
  std::fprintf(stderr, "%s:%d: Eigen assertion failed: %s\n", file, line, condition);
  std::abort();
}
}  // namespace lspi_test

[[gnu::noinline]] void* operator new(std::size_t size) {
  ++g_news;
  if (refuse_allocation()) throw std::bad_alloc();
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's buffer uses them), so that every pair matches.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++g_news;
  if (refuse_allocation()) return nullptr;
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
