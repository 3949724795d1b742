// Arm<1, 1..5> behind LoadedArm (fixed_arms.hpp).
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath1(const ArmParameters& p) {
  return makeAny<1>(p, std::make_integer_sequence<int, 5>());
}

}  // namespace flexlink::tools::runner
