// Counting global operator new for the allocs_per_call benchmark counter.
#include <atomic>
#include <cstdlib>
#include <new>

std::atomic<long> gFlexlinkAllocations{0};

namespace {
void* counted(std::size_t size) {
  gFlexlinkAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted(size); }
void* operator new[](std::size_t size) { return counted(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
