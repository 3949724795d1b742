// Arm<1, 3> and Arm<2, 2> behind LoadedArm (fixed_arms.hpp), in place of fixed_arms_<links>.cpp
// when FLEXLINK_RUNNER_ALL_SIZES is OFF: the sizes of the CLI tests' arms.
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeExampleSizePath(const ArmParameters& p) {
  return p.links.size() == 1 ? make<1, 3>(p) : make<2, 2>(p);
}
std::unique_ptr<FixedPath> makeFixedPath1(const ArmParameters&) { return nullptr; }
std::unique_ptr<FixedPath> makeFixedPath2(const ArmParameters&) { return nullptr; }
std::unique_ptr<FixedPath> makeFixedPath3(const ArmParameters&) { return nullptr; }

}  // namespace flexlink::tools::runner
