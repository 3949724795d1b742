// The scaling cases with 1 link(s), 1..5 modes each (bench_scaling.hpp).
#include "bench_scaling.hpp"

// clang-format off
FLEXLINK_SIZE(1, 1)
FLEXLINK_SIZE(1, 2)
FLEXLINK_SIZE(1, 3)
FLEXLINK_SIZE(1, 4)
FLEXLINK_SIZE(1, 5)
// clang-format on
