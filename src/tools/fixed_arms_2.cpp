// Arm<2, 1>, <2, 3>, <2, 5> behind LoadedArm (fixed_arms.hpp): the sizes with 2 links
// that no shipped example has.
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath2(const ArmParameters& p) { return makeAny<2, 1, 3, 5>(p); }

}  // namespace flexlink::tools::runner
