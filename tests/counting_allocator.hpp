// A global operator new that counts allocations (replacement in counting_allocator.cpp).
#pragma once
namespace flexlink::test {
long allocationCount() noexcept;
}
