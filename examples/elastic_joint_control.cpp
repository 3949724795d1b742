// Controllers for an arm with elastic joints (flexlink/joints/), in a vertical plane: a motor-side
// PD that tracks a rest-to-rest motion of the links, and the same PD with gravity and feedforward
// from the joint-space inverse dynamics of the link model (De Luca, "Feedforward/feedback laws
// for the control of flexible robots", ICRA 2000; Tomei 1991 for the motor-side PD):
//   tau_d(t)   the joint torques that move the links along theta_d(t) with their deflections
//              free (simulateJointMotion: jointSpaceInverseDynamics along the motion, gravity
//              included);
//   theta_m,d  = r (theta_d + tau_d / k), the motors' angles that twist the springs by tau_d / k;
//   u          = tau_d / r + J_m r theta_d''                    (feedforward)
//              + (kp (theta_m,d - theta_m) / r + kd (r theta_d' - theta_m') / r) / r   (PD)
// The feedforward neglects J_m theta_m'' beyond r theta_d'' (it would need tau_d'', the fourth
// derivative of theta_d) and the rotors' share of the links' inertia.
// Prints the tracking errors of both and exits non-zero unless the feedforward cuts the PD's peak
// error at least fivefold and ends within 5 mrad of the target (measured: 6.9-fold, 0.027 against
// 0.18 rad; 1.1 mrad at 5 s, where the PD with the start's gravity is still 84 mrad off).
#include <algorithm>
#include <cstdio>
#include <flexlink/flexlink.hpp>
#include <flexlink/simulate/cvode.hpp>
#include <flexlink/simulate/joint_motion.hpp>
#include <flexlink/simulate/rk4.hpp>

int main() {
  using namespace flexlink;
  ArmParameters p = deLucaSiciliano1991Arm();
  p.gravity = {0.0, -9.81};                                   // a vertical plane, y up
  p.damping.structural = Damping::Structural::SqrtStiffness;  // D = 0.1 sqrt(K), the paper's
  p.damping.value = 0.1;
  JointParameters joint;  // as in examples/elastic_joints.yaml: k 50 N m/rad, r 50, J_m 2e-5
  joint.stiffness = 50.0;
  joint.damping = 0.05;
  joint.motorInertia = 2e-5;
  joint.gearRatio = 50.0;
  for (auto& link : p.links) {
    link.rigidity = 100.0;  // stiffer links than the paper's, which fold under gravity
    link.joint = joint;
  }
  const DynamicArm links(p);  // the link model: rigid joints
  const ElasticJointArm<DynamicArm> arm(p);
  const double r = joint.gearRatio, k = joint.stiffness, Jm = joint.motorInertia;

  // the links' motion: from the posture held at rest by the springs to (0.8, -0.5) rad
  const Eigen::VectorXd start = Eigen::Vector2d(0.0, 0.0), move = Eigen::Vector2d(0.8, -0.5);
  const double moveTime = 1.5, duration = 5.0, dt = 1e-3;
  const auto motion = JointMotion<Eigen::Dynamic>::restToRest(start, move, moveTime);
  const auto desired = [&](double t) { return motion(std::min(t, moveTime)); };

  // tau_d(t) along the motion (deflections from the held posture's), sampled every dt
  const auto held = holdingEquilibrium(arm, start);
  Trajectory<DynamicArm> inverse;
  Rk4Options rk4;
  rk4.step = dt;
  rk4.duration = duration;
  rk4.outputStep = dt;
  simulateJointMotion(links, motion, held.q.segment(2, 4), Eigen::VectorXd::Zero(4), rk4, inverse);
  const auto feedforwardTorque = [&](double t) {
    const double s = std::clamp(t / dt, 0.0, static_cast<double>(inverse.size() - 1));
    const std::size_t i = std::min(static_cast<std::size_t>(s), inverse.size() - 2);
    const double w = s - static_cast<double>(i);
    return Eigen::VectorXd((1.0 - w) * inverse.u[i] + w * inverse.u[i + 1]);
  };

  const Eigen::Vector2d kp(60.0, 20.0), kd(6.0, 2.0);  // at the joints [N m/rad], [N m s/rad]
  CvodeOptions c;
  c.relativeTolerance = 1e-8;
  c.absoluteTolerance = 1e-10;
  c.duration = duration;
  c.outputStep = 0.01;
  double peak[2] = {0.0, 0.0}, last[2] = {0.0, 0.0};
  for (const bool feedforward : {false, true}) {
    Eigen::VectorXd u(2);
    const auto law = [&](double t, const auto& x, const auto& xd) -> const Eigen::VectorXd& {
      const auto d = desired(t);
      Eigen::VectorXd target = r * d.position, rate = r * d.velocity;  // theta_m,d, its rate
      u.setZero();
      if (feedforward) {
        const Eigen::VectorXd tau = feedforwardTorque(t);
        target += (r / k) * tau;
        u = tau / r + Jm * r * d.acceleration;
      } else {  // the PD alone, with the springs' static twist of the start (gravity at t = 0)
        target += held.q.tail(2) - r * start;
        u = held.u;
      }
      u.array() += (kp.array() * (target - x.tail(2)).array() / r +
                    kd.array() * (rate - xd.tail(2)).array() / r) /
                   r;
      return u;
    };
    Trajectory<ElasticJointArm<DynamicArm>> run;
    simulateCvode(arm, held.q, Eigen::VectorXd::Zero(8), law, c, run);
    double worst = 0.0;
    for (std::size_t s = 0; s < run.size(); ++s)
      worst =
          std::max(worst, (run.q[s].head(2) - desired(run.time[s]).position).cwiseAbs().maxCoeff());
    const double final = (run.q.back().head(2) - (start + move)).cwiseAbs().maxCoeff();
    peak[feedforward] = worst;
    last[feedforward] = final;
    std::printf("%-38s peak |theta - theta_d| %.4f rad, at %.1f s %.2e rad, %ld CVODE steps\n",
                feedforward ? "PD + gravity + feedforward (tau_d):"
                            : "motor-side PD (gravity of the start):",
                worst, duration, final, run.stats.steps);
  }
  std::printf("the feedforward cuts the peak tracking error %.1f-fold\n", peak[0] / peak[1]);
  return peak[1] * 5.0 <= peak[0] && last[1] < 5e-3 && last[1] * 10.0 < last[0] ? 0 : 1;
}
