// The scaling cases with 6 link(s), 1..5 modes each (bench_scaling.hpp).
#include "bench_scaling.hpp"

// clang-format off
FLEXLINK_SIZE(6, 1)
FLEXLINK_SIZE(6, 2)
FLEXLINK_SIZE(6, 3)
FLEXLINK_SIZE(6, 4)
FLEXLINK_SIZE(6, 5)
// clang-format on
