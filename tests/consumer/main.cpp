// Evaluates the paper's arm and runs one CVODE simulation through the installed package.
#include <cstdio>
#include <flexlink/flexlink.hpp>
#include <flexlink/simulate/cvode.hpp>
#include <flexlink/simulate/inputs.hpp>

int main() {
  const flexlink::Arm<2, 2> arm(flexlink::deLucaSiciliano1991Arm());
  using V = flexlink::Arm<2, 2>::Vector;
  const V q = V::Zero(), qd = V::Zero();
  const V qdd = flexlink::forwardDynamics(arm, q, qd, Eigen::Vector2d(0.1, 0.0));
  flexlink::Trajectory<flexlink::Arm<2, 2>> out;
  flexlink::CvodeOptions options;
  options.duration = 0.1;
  flexlink::simulateCvode(arm, q, qd, flexlink::ZeroTorque<2>{}, options, out);
  std::printf("f11 = %.2f Hz, qdd1 = %.4f, samples = %zu\n", arm.modeSet(0).frequencyHz()(0),
              qdd(0), out.size());
  return (std::abs(arm.modeSet(0).frequencyHz()(0) - 0.48) < 0.005 && out.size() == 101) ? 0 : 1;
}
