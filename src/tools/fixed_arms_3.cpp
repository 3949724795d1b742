// Arm<3, 1..3> behind LoadedArm (fixed_arms.hpp).
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath3(const ArmParameters& p) {
  return makeAny<3>(p, std::make_integer_sequence<int, 3>());
}

}  // namespace flexlink::tools::runner
