// What an FMU instance integrates and evaluates per step, on a fixed-size arm type where one is
// compiled here (fmu_engine.cpp) and on DynamicArm otherwise: forward dynamics (Model Exchange's
// derivatives), RK4 and CVODE between communication points (Co-Simulation).
#pragma once

#include <memory>
#include <string>

#include "flexlink/flexlink.hpp"
#include "flexlink/simulate/cvode.hpp"

namespace flexlink::fmu {

class Engine {
 public:
  virtual ~Engine() = default;
  /// The arm type that runs, e.g. "Arm<2, 2>" or "DynamicArm".
  virtual std::string name() const = 0;
  /// qdd at (q, qd, u) (arrays of the arm's sizes); false where B(q) is not positive definite.
  virtual bool accelerations(const double* q, const double* qd, const double* u,
                             double* qdd) noexcept = 0;
  /// `steps` RK4 steps of `dt` from time t with u held; false (and the state of the failed step
  /// left as it is) where B(q) is not positive definite or the state is not finite.
  virtual bool rk4(double t, double dt, long steps, const Eigen::VectorXd& u, Eigen::VectorXd& q,
                   Eigen::VectorXd& qd) noexcept = 0;
  /// Starts CVODE at (t, q, qd) with `options` (its method, tolerances and maximum step).
  virtual void startCvode(const CvodeOptions& options, double t, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd) = 0;
  /// A CVODE step of h with u held (restarted where u changed), after startCvode; throws
  /// IntegrationError.
  virtual void cvodeStep(const Eigen::VectorXd& u, double h, Eigen::VectorXd& q,
                         Eigen::VectorXd& qd) = 0;
};

/// The engine of `parameters`' arm: a fixed-size type for the paper's arm size (2 links x 2
/// modes) and 1 x 3, DynamicArm for the others, ElasticJointArm<DynamicArm> with elastic joints.
std::unique_ptr<Engine> makeEngine(const ArmParameters& parameters);

}  // namespace flexlink::fmu
