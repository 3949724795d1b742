// A controller in the loop: joint PD with tip-deflection-rate feedback on the paper's arm
// (with structural damping), sampled at 1 kHz by the RK4 driver (u held over each step).
// Prints the final joint error and residual deflection, and exits non-zero if the arm did
// not settle.
#include <cstdio>
#include <flexlink/flexlink.hpp>
#include <flexlink/simulate/rk4.hpp>

int main() {
  flexlink::ArmParameters parameters = flexlink::deLucaSiciliano1991Arm();
  parameters.damping = {{}, flexlink::Damping::Structural::SqrtStiffness, 0.1};
  const flexlink::Arm<2, 2> arm(parameters);
  using V = flexlink::Arm<2, 2>::Vector;

  const Eigen::Vector2d target(0.5, -0.3);    // joint set point [rad]
  const double kp = 2.0, kd = 0.4, kf = 2.0;  // [N m/rad], [N m s/rad], [N s]
  auto controller = [&](double, const V& q, const V& qd) {
    // d/dt y_i(l_i) of each link from the modal rates
    const Eigen::Vector2d tipRate(arm.tipValues().segment<2>(2).dot(qd.segment<2>(2)),
                                  arm.tipValues().segment<2>(4).dot(qd.segment<2>(4)));
    return Eigen::Vector2d(kp * (target - q.head<2>()) - kd * qd.head<2>() - kf * tipRate);
  };

  flexlink::Trajectory<flexlink::Arm<2, 2>> run;
  flexlink::Rk4Options options;
  options.duration = 10.0;
  options.outputStep = 0.5;
  flexlink::simulateRk4(arm, V::Zero(), V::Zero(), controller, options, run);
  for (std::size_t k = 0; k < run.size(); k += 2) {
    std::printf(
        "t = %4.1f s  theta = (%+.4f, %+.4f) rad  tip deflections = (%+.2e, %+.2e) m  u = (%+.3f, "
        "%+.3f) N m\n",
        run.time[k], run.q[k](0), run.q[k](1), run.tipDeflection[k](0), run.tipDeflection[k](1),
        run.u[k](0), run.u[k](1));
  }
  const double error = (run.q.back().head<2>() - target).cwiseAbs().maxCoeff();
  std::printf("final joint error %.2e rad, %ld RK4 steps in %.1f ms\n", error, run.stats.steps,
              run.wallSeconds * 1e3);
  return error < 2e-3 ? 0 : 1;
}
