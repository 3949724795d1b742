// The scaling cases with 3 link(s), 1..5 modes each (bench_scaling.hpp).
#include "bench_scaling.hpp"

// clang-format off
FLEXLINK_SIZE(3, 1)
FLEXLINK_SIZE(3, 2)
FLEXLINK_SIZE(3, 3)
FLEXLINK_SIZE(3, 4)
FLEXLINK_SIZE(3, 5)
// clang-format on
