/// \file
/// Prescribed joint motion (joint_motion.hpp) integrated by CVODE (cvode.hpp; component
/// flexlink::cvode): the same model as simulateJointMotion, with error control.
#pragma once

#include <vector>

#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/joint_motion.hpp"

namespace flexlink {

/// Follows `motion` from the deflections (delta0, deltaDot0) (N - n entries) with CVODE over
/// [t0, t0 + duration] (CvodeOptions), recording (t, q, qd, u) on the output grid with the joints
/// exactly where the motion puts them and u the joint torques that realise it. The joint
/// coordinates of CVODE's state integrate the motion's accelerations but are never read. The end
/// of the motion's own duration ends an integration piece. Throws IntegrationError on failure.
template <class ArmT, class Motion, class DerivedD, class DerivedV, class Recorder>
void simulateJointMotionCvode(const ArmT& arm, const Motion& motion,
                              const Eigen::MatrixBase<DerivedD>& delta0,
                              const Eigen::MatrixBase<DerivedV>& deltaDot0,
                              const CvodeOptions& options, Recorder& out) {
  detail::checkJointMotion(arm, motion, delta0, deltaDot0);
  const int n = arm.links(), N = arm.coordinates();
  typename ArmT::Vector q0(N), qd0(N);
  q0.tail(N - n) = delta0;
  qd0.tail(N - n) = deltaDot0;
  const auto start = motion(0.0);
  q0.head(n) = start.position;
  qd0.head(n) = start.velocity;
  detail::PrescribedJoints<ArmT, Motion> model{arm, motion, options.startTime};
  detail::integrateCvode(arm, q0, qd0, model, options, out,
                         std::vector<double>{options.startTime + motion.duration()});
}

}  // namespace flexlink
