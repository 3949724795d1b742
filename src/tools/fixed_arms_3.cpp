// Arm<3, 1>, <3, 2> behind LoadedArm (fixed_arms.hpp): the sizes with 3 links
// that no shipped example has.
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath3(const ArmParameters& p) { return makeAny<3, 1, 2>(p); }

}  // namespace flexlink::tools::runner
