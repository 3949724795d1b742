// The scaling cases with 5 link(s), 1..5 modes each (bench_scaling.hpp).
#include "bench_scaling.hpp"

// clang-format off
FLEXLINK_SIZE(5, 1)
FLEXLINK_SIZE(5, 2)
FLEXLINK_SIZE(5, 3)
FLEXLINK_SIZE(5, 4)
FLEXLINK_SIZE(5, 5)
// clang-format on
