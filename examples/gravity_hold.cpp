// A gravity-compensated hold of the paper's arm in a vertical plane (EI = 50 N m^2: held
// horizontal, link 1's tip sags 1.2 cm under the arm's weight): joint PD plus the holding
// torques of the static equilibrium at the target, u = u_eq(theta*) + Kp (theta* - theta) -
// Kd dtheta, with the equilibrium from Newton's method (flexlink/arm/statics.hpp). Without the
// feedforward the PD alone leaves a steady joint error.
//
// Exits non-zero unless the compensated arm settles on the static equilibrium (joint error
// and deflection error below 1e-4) while the uncompensated one misses it by > 1e-2 rad.
#include <cstdio>
#include <flexlink/flexlink.hpp>
#include <flexlink/simulate/rk4.hpp>

int main() {
  using ArmType = flexlink::Arm<2, 2>;
  using V = ArmType::Vector;
  flexlink::ArmParameters parameters = flexlink::deLucaSiciliano1991Arm();
  for (auto& link : parameters.links) link.rigidity = 50.0;
  parameters.gravity = {0.0, -9.81};
  parameters.damping = {{}, flexlink::Damping::Structural::ModalRatio, 0.02};
  const ArmType arm(parameters);

  const Eigen::Vector2d target(0.6, -0.9);  // [rad]: link 1 up 34 deg, link 2 folded down
  const auto hold = flexlink::holdingEquilibrium(arm, target);
  std::printf(
      "static equilibrium at theta* = (%.2f, %.2f) rad: Newton %d iteration(s), "
      "residual %.1e\n",
      target(0), target(1), hold.iterations, hold.residual);
  std::printf(
      "  holding torques u_eq = (%+.5f, %+.5f) N m, deflections = (%+.3e, %+.3e, %+.3e, "
      "%+.3e)\n",
      hold.u(0), hold.u(1), hold.q(2), hold.q(3), hold.q(4), hold.q(5));

  // Joint 2 sees a very small effective inertia (B^-1 has ~4e3 at (theta2, theta2): link 1
  // bends under it), so its derivative gain stays small for the 4 kHz sampled loop.
  const Eigen::Vector2d kp(10.0, 2.0), kd(2.0, 0.2);  // [N m/rad], [N m s/rad]
  auto run = [&](bool compensate) {
    auto controller = [&](double, const V& q, const V& qd) {
      Eigen::Vector2d u = kp.cwiseProduct(target - q.head<2>()) - kd.cwiseProduct(qd.head<2>());
      if (compensate) u += hold.u;
      return u;
    };
    flexlink::Rk4Options options;
    options.step = 2.5e-4;
    options.duration = 12.0;
    options.outputStep = 1.5;
    flexlink::Trajectory<ArmType> tr;
    flexlink::simulateRk4(arm, V::Zero(), V::Zero(), controller, options, tr);  // from horizontal
    return tr;
  };
  const auto compensated = run(true), plain = run(false);
  std::printf("\n   t [s]   compensated theta - theta*      PD only theta - theta*\n");
  for (std::size_t k = 0; k < compensated.size(); ++k) {
    std::printf("  %5.1f    %+.2e %+.2e           %+.2e %+.2e\n", compensated.time[k],
                compensated.q[k](0) - target(0), compensated.q[k](1) - target(1),
                plain.q[k](0) - target(0), plain.q[k](1) - target(1));
  }
  const double error = (compensated.q.back() - hold.q).cwiseAbs().maxCoeff();
  const double plainError = (plain.q.back().head<2>() - target).cwiseAbs().maxCoeff();
  std::printf("\ncompensated: max |q - q_eq| = %.2e at t = 12 s; PD only: joint error %.3f rad\n",
              error, plainError);
  const bool ok = error < 1e-4 && plainError > 1e-2;
  std::printf("%s\n", ok ? "gravity hold OK" : "gravity hold FAILED");
  return ok ? 0 : 1;
}
