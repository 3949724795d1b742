// Arm<2, 1..5> behind LoadedArm (fixed_arms.hpp).
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath2(const ArmParameters& p) {
  return makeAny<2>(p, std::make_integer_sequence<int, 5>());
}

}  // namespace flexlink::tools::runner
