// Arm<1, 1>, <1, 2>, <1, 5> behind LoadedArm (fixed_arms.hpp): the sizes with 1 link
// that no shipped example has.
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath1(const ArmParameters& p) { return makeAny<1, 1, 2, 5>(p); }

}  // namespace flexlink::tools::runner
