// Forward dynamics of the paper's arm through the installed header-only core.
#include <cmath>
#include <cstdio>
#include <flexlink/flexlink.hpp>

int main() {
  const flexlink::Arm<2, 2> arm(flexlink::deLucaSiciliano1991Arm());
  using V = flexlink::Arm<2, 2>::Vector;
  const V qdd = flexlink::forwardDynamics(arm, V::Zero(), V::Zero(), Eigen::Vector2d(0.1, 0.0));
  // the same through a workspace of the kernel plan (docs/cpp.md, "Compile time")
  auto data = flexlink::createData<flexlink::plan::Kernel>(arm);
  const bool ok =
      flexlink::forwardDynamics(arm, data, V::Zero(), V::Zero(), Eigen::Vector2d(0.1, 0.0));
  std::printf("f11 = %.2f Hz, qdd1 = %.4f\n", arm.modeSet(0).frequencyHz()(0), qdd(0));
  return std::abs(arm.modeSet(0).frequencyHz()(0) - 0.48) < 0.005 && qdd.allFinite() && ok &&
                 (data.qdd - qdd).norm() <= 1e-15 * qdd.norm()
             ? 0
             : 1;
}
