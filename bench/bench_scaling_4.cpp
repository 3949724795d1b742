// The scaling cases with 4 link(s), 1..5 modes each (bench_scaling.hpp).
#include "bench_scaling.hpp"

// clang-format off
FLEXLINK_SIZE(4, 1)
FLEXLINK_SIZE(4, 2)
FLEXLINK_SIZE(4, 3)
FLEXLINK_SIZE(4, 4)
FLEXLINK_SIZE(4, 5)
// clang-format on
