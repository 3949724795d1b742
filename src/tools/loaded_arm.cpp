// The choice of LoadedArm's fixed-size type: every size with a generated kernel (1x1..1x5,
// 2x1..2x5, 3x1..3x3), compiled in fixed_arms_<links>.cpp.
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath(const ArmParameters& p) {
  switch (p.links.size()) {
    case 1:
      return makeFixedPath1(p);
    case 2:
      return makeFixedPath2(p);
    case 3:
      return makeFixedPath3(p);
    default:
      return nullptr;
  }
}

}  // namespace flexlink::tools::runner
