// Arm<1, 3>, <1, 4>, <2, 2>, <2, 4>, <3, 3> behind LoadedArm (fixed_arms.hpp): the sizes of the
// shipped example arms, which the tests simulate.
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeExampleSizePath(const ArmParameters& p) {
  switch (p.links.size()) {
    case 1:
      return makeAny<1, 3, 4>(p);
    case 2:
      return makeAny<2, 2, 4>(p);
    case 3:
      return makeAny<3, 3>(p);
    default:
      return nullptr;
  }
}

}  // namespace flexlink::tools::runner
