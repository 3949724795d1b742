// The scaling cases with 2 link(s), 1..5 modes each (bench_scaling.hpp).
#include "bench_scaling.hpp"

// clang-format off
// 2x2 by value is BM_ForwardDynamics_2x2 (bench_flexlink.cpp)
FLEXLINK_SCALING(2, 1)
FLEXLINK_SCALING(2, 3)
FLEXLINK_SCALING(2, 4)
FLEXLINK_SCALING(2, 5)
FLEXLINK_PLAN(2, 1) FLEXLINK_PLAN(2, 2) FLEXLINK_PLAN(2, 3) FLEXLINK_PLAN(2, 4) FLEXLINK_PLAN(2, 5)
FLEXLINK_TABLE(2, 1) FLEXLINK_TABLE(2, 2) FLEXLINK_TABLE(2, 3) FLEXLINK_TABLE(2, 4) FLEXLINK_TABLE(2, 5)
    // clang-format on
