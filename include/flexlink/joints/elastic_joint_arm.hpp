/// \file
/// An arm whose joints are elastic and driven by motors through gears (Spong 1987, "Modeling and
/// control of elastic joint robots"; De Luca and Book, "Robots with flexible elements", Springer
/// Handbook of Robotics, ch. 11): any link model (LinkArm: Arm<n, m...> or DynamicArm under any
/// of the three models) with, per joint i, the motor angle theta_m,i as one more coordinate.
///
/// Coordinates x = (q, theta_m): q the link model's (theta, delta), theta_m the motors' angles
/// relative to their stators on link i-1. Joint i's spring and damper act between the gear's
/// output theta_m,i / r_i and theta_i: tau_i = k_i (theta_m,i / r_i - theta_i) + d_i (rates).
/// Rotor i turns at a_i^T qd + theta_m,i' where a_i^T qd is the angular velocity of link i-1's
/// tip frame (a_1 = 0): in all three models that frame turns by the joint angles and the tip
/// slopes of the links before, linear in q, so the matrix A of the a_i is constant and the
/// rotors add no velocity terms. Kinetic energy:
///   T = T_links(q, qd) + 1/2 sum_i J_m,i ((a_i^T qd)^2 + 2 c a_i^T qd theta_m,i' + theta_m,i'^2)
/// with c = 1 for RotorCoupling::Complete and c = 0 for Reduced.
#pragma once

#include <Eigen/Core>
#include <string>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/core/exception.hpp"

namespace flexlink {

template <class LinkArm>
class ElasticJointArm {
 public:
  using Links = LinkArm;
  static constexpr int n = LinkArm::Traits::links;
  static constexpr int linkSize = LinkArm::Traits::coordinates;
  static constexpr int size =
      (n == Eigen::Dynamic || linkSize == Eigen::Dynamic) ? Eigen::Dynamic : linkSize + n;
  struct Traits {
    static constexpr int links = n;
    static constexpr int coordinates = size;
    static constexpr bool fixedSize = LinkArm::Traits::fixedSize;
  };
  struct Kernel {  // (no generated kernel: the integrators' general path)
    static constexpr bool available = false;
  };
  using Vector = Eigen::Matrix<double, size, 1>;  ///< x = (q, theta_m), its rates
  using Matrix = Eigen::Matrix<double, size, size>;
  using JointVector = typename LinkArm::JointVector;  ///< motor torques, joint quantities
  using LinkVector = typename LinkArm::Vector;
  using CarrierMatrix = Eigen::Matrix<double, n, linkSize>;  ///< A: rows a_i^T
  using InputMatrix = Eigen::Matrix<double, size, n>;        ///< x'' per motor torque

  /// The link model of `p` with the elastic joint of every links[i].joint; throws
  /// InvalidParameter naming a link without one (every joint elastic, or use Arm).
  explicit ElasticJointArm(const ArmParameters& p) : links_(p), coupling_(p.rotorCoupling) {
    const int L = links_.links();
    for (int i = 0; i < L; ++i) {
      if (!p.links[static_cast<std::size_t>(i)].joint)
        throw InvalidParameter("links[" + std::to_string(i) +
                               "].joint: missing; an ElasticJointArm needs every joint elastic "
                               "(mixed rigid and elastic joints are not supported)");
    }
    stiffness_.resize(L), damping_.resize(L), motorInertia_.resize(L), gearRatio_.resize(L);
    viscous_.resize(L), coulomb_.resize(L), smoothing_.resize(L);
    for (int i = 0; i < L; ++i) {
      const JointParameters& j = *p.links[static_cast<std::size_t>(i)].joint;
      stiffness_(i) = j.stiffness;
      damping_(i) = j.damping;
      motorInertia_(i) = j.motorInertia;
      gearRatio_(i) = j.gearRatio;
      viscous_(i) = j.friction.viscous;
      coulomb_(i) = j.friction.coulomb;
      smoothing_(i) = j.friction.smoothing;
    }
    // a_i: joint angles and tip slopes of links 0..i-1 (kinematics.hpp's frame composition)
    carrier_.setZero(L, links_.coordinates());
    for (int i = 1; i < L; ++i) {
      carrier_.row(i) = carrier_.row(i - 1);
      carrier_(i, i - 1) = 1.0;
      for (int k = 0; k < links_.modes(i - 1); ++k) {
        const int c = links_.offset(i - 1) + k;
        carrier_(i, c) = links_.tipSlopes()(c);
      }
    }
  }

  const LinkArm& linkArm() const noexcept { return links_; }
  int links() const noexcept { return links_.links(); }
  int linkCoordinates() const noexcept { return links_.coordinates(); }
  int coordinates() const noexcept { return links_.coordinates() + links_.links(); }
  ArmModel model() const noexcept { return links_.model(); }
  bool usesRecursion() const noexcept { return links_.usesRecursion(); }
  int modes(int link) const noexcept { return links_.modes(link); }
  int offset(int link) const noexcept { return links_.offset(link); }
  int linkOfCoordinate(int k) const noexcept { return links_.linkOfCoordinate(k); }
  const LinkParameters& link(int i) const noexcept { return links_.link(i); }
  RotorCoupling coupling() const noexcept { return coupling_; }
  /// 1 for the complete model, 0 for the reduced one (the rotor cross term's factor c).
  double couplingFactor() const noexcept { return coupling_ == RotorCoupling::Complete; }

  const JointVector& jointStiffness() const noexcept { return stiffness_; }     ///< k [N m/rad]
  const JointVector& jointDamping() const noexcept { return damping_; }         ///< d
  const JointVector& motorInertia() const noexcept { return motorInertia_; }    ///< J_m
  const JointVector& gearRatio() const noexcept { return gearRatio_; }          ///< r
  const JointVector& frictionViscous() const noexcept { return viscous_; }      ///< [N m s]
  const JointVector& frictionCoulomb() const noexcept { return coulomb_; }      ///< [N m]
  const JointVector& frictionSmoothing() const noexcept { return smoothing_; }  ///< [rad/s]
  /// A (n x N): row i maps qd to the angular velocity of the frame that carries rotor i.
  const CarrierMatrix& carrier() const noexcept { return carrier_; }

  /// Checks that x has N + n entries (throws DimensionMismatch naming `name`).
  template <class Derived>
  void checkCoordinates(const Eigen::MatrixBase<Derived>& x, const std::string& name = "x") const {
    detail::requireSize(name, static_cast<long>(x.size()), coordinates());
  }

 private:
  LinkArm links_;
  RotorCoupling coupling_;
  JointVector stiffness_, damping_, motorInertia_, gearRatio_, viscous_, coulomb_, smoothing_;
  CarrierMatrix carrier_;
};

/// Name of coordinate k of x: the link model's names, then "theta_m1".."theta_mn".
template <class LinkArm>
std::string coordinateName(const ElasticJointArm<LinkArm>& arm, int k) {
  if (k >= arm.linkCoordinates()) return "theta_m" + std::to_string(k - arm.linkCoordinates() + 1);
  return coordinateName(arm.linkArm(), k);
}

}  // namespace flexlink
