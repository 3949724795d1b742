/// \file
/// Physical parameters of a planar flexible arm (paper Sec. II-III and VII), validated at
/// setup. Units: SI throughout (m, kg, kg/m, N m^2, kg m^2, N m s/rad, N s/m).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "flexlink/core/exception.hpp"

namespace flexlink {

/// Friction inside an elastic joint's motor and gear, on the motor's rate w relative to its
/// stator (link i-1): viscous w + coulomb tanh(w / smoothing), Coulomb friction regularised so
/// that the right-hand side stays smooth (tanh reaches 0.76 coulomb at w = smoothing).
struct JointFriction {
  double viscous = 0.0;     ///< [N m s/rad]
  double coulomb = 0.0;     ///< [N m]
  double smoothing = 0.01;  ///< [rad/s]

  void validate(const std::string& prefix) const {
    detail::requireNonNegative(prefix + ".viscous", viscous);
    detail::requireNonNegative(prefix + ".coulomb", coulomb);
    detail::requirePositive(prefix + ".smoothing", smoothing);
  }
};

/// An elastic joint (a harmonic drive, say): the motor on link i-1 turns theta_m; the gear's
/// output theta_m / r drives link i through a torsional spring and damper,
/// tau = k (theta_m / r - theta) + d (theta_m' / r - theta') (ElasticJointArm).
struct JointParameters {
  double stiffness = 0.0;     ///< k_i [N m/rad]
  double damping = 0.0;       ///< d_i [N m s/rad]
  double motorInertia = 0.0;  ///< J_m,i [kg m^2], the rotor (and the gear's input) about its axis
  double gearRatio = 1.0;     ///< r_i: motor turns per turn of the gear's output
  JointFriction friction;

  void validate(const std::string& prefix) const {
    detail::requirePositive(prefix + ".stiffness", stiffness);
    detail::requireNonNegative(prefix + ".damping", damping);
    detail::requirePositive(prefix + ".motor_inertia", motorInertia);
    detail::requirePositive(prefix + ".gear_ratio", gearRatio);
    friction.validate(prefix + ".friction");
  }
};

/// One link as a uniform Euler-Bernoulli beam, with the hub (actuator) at its base joint.
struct LinkParameters {
  double length = 0.0;      ///< l_i [m]
  double density = 0.0;     ///< rho_i [kg/m]
  double rigidity = 0.0;    ///< (EI)_i [N m^2]
  double hubMass = 0.0;     ///< m_hi [kg], at joint i
  double hubInertia = 0.0;  ///< J_hi [kg m^2], rotates with the frame of link i (eq. 9)
  int modes = 0;            ///< m_i, assumed modes of this link (0: rigid link)
  /// The joint at the link's base, if elastic (ElasticJointArm); Arm has rigid joints and
  /// ignores it.
  std::optional<JointParameters> joint;

  double mass() const noexcept { return density * length; }

  void validate(const std::string& prefix) const {
    detail::requirePositive(prefix + ".length", length);
    detail::requirePositive(prefix + ".density", density);
    detail::requirePositive(prefix + ".rigidity", rigidity);
    detail::requireNonNegative(prefix + ".hub_mass", hubMass);
    detail::requireNonNegative(prefix + ".hub_inertia", hubInertia);
    if (modes < 0) {
      throw InvalidParameter(prefix + ".modes must be non-negative, got " + std::to_string(modes));
    }
    if (joint) joint->validate(prefix + ".joint");
  }
};

/// Payload at the tip of the last link: a point mass with its own inertia (eq. 11).
struct Payload {
  double mass = 0.0;     ///< m_p [kg]
  double inertia = 0.0;  ///< J_p [kg m^2]

  void validate(const std::string& prefix = "payload") const {
    detail::requireNonNegative(prefix + ".mass", mass);
    detail::requireNonNegative(prefix + ".inertia", inertia);
  }
};

/// How each link's tip body (M_L, J_L, MD of eq. 16) is taken from the distal chain.
struct BoundaryConditions {
  enum class FirstMoment {
    Zero,              ///< the paper's choice: (MD)_i = 0, J_L at the reference pose (Sec. VI)
    ExactAtReference,  ///< (MD)_i of the rigid distal chain at the reference pose
  };
  FirstMoment firstMoment = FirstMoment::Zero;
  /// Reference joint angles theta_1..theta_n [rad] of the distal joints; empty means all 0.
  std::vector<double> referenceAngles;
};

/// Joint viscous friction and link structural damping, D of eq. (25).
struct Damping {
  enum class Structural {
    None,           ///< no structural damping
    SqrtStiffness,  ///< D_k = factor * sqrt(K_k) (the paper's Sec. VII uses factor 0.1)
    ModalRatio,     ///< D_k = 2 zeta omega_k m_i (damping ratio zeta of each mode)
  };
  std::vector<double> joint;  ///< viscous coefficient per joint [N m s/rad]; empty means 0
  Structural structural = Structural::None;
  double value = 0.0;  ///< the factor or zeta
};

/// Which equations of motion an Arm evaluates (docs/models.md).
enum class ArmModel {
  FirstOrder,  ///< the paper's model: kinematics and B(q) to first order in the deflections
  Nonlinear,   ///< exact end rotations, axial foreshortening, the full kinetic energy
  /// links as inextensible rods described by their rotation field: valid at any deflection
  GeometricallyExact,
};

/// The arm file's name of a model: "first_order", "nonlinear" or "geometrically_exact".
inline const char* modelName(ArmModel model) noexcept {
  switch (model) {
    case ArmModel::Nonlinear:
      return "nonlinear";
    case ArmModel::GeometricallyExact:
      return "geometrically_exact";
    case ArmModel::FirstOrder:
      break;
  }
  return "first_order";
}

/// How an elastic joint's rotor enters the kinetic energy (docs/models.md, "Elastic joints").
enum class RotorCoupling {
  /// the rotor's angular velocity is its carrier's (link i-1's tip frame) plus its own spin
  Complete,
  /// the cross term of the two is neglected (Spong's assumption; De Luca's reduced model)
  Reduced,
};

/// Everything needed to build an arm model.
struct ArmParameters {
  std::vector<LinkParameters> links;
  ArmModel model = ArmModel::FirstOrder;
  Payload payload;
  BoundaryConditions boundary;
  Damping damping;
  /// Acceleration of gravity in the base frame [m/s^2], acting in the plane of motion; the
  /// default {0, 0} is the paper's horizontal plane. {0, -9.81}: vertical plane, y up.
  std::array<double, 2> gravity{0.0, 0.0};
  /// Geometrically exact model: each link's panel count, as setup chooses it, is multiplied by
  /// this (1..64; 1: as chosen, whose doubling changes B and h by less than 1e-10 relative).
  int quadratureRefinement = 1;
  /// Elastic joints (links[i].joint): the rotors' kinetic energy.
  RotorCoupling rotorCoupling = RotorCoupling::Complete;

  bool hasGravity() const noexcept { return gravity[0] != 0.0 || gravity[1] != 0.0; }

  void validate() const {
    if (links.empty()) throw InvalidParameter("links: an arm needs at least one link, got 0");
    for (std::size_t i = 0; i < links.size(); ++i) {
      links[i].validate("links[" + std::to_string(i) + "]");
    }
    payload.validate();
    if (!boundary.referenceAngles.empty()) {
      detail::requireSize("boundary.reference_angles",
                          static_cast<long>(boundary.referenceAngles.size()),
                          static_cast<long>(links.size()));
      for (std::size_t i = 0; i < boundary.referenceAngles.size(); ++i) {
        detail::requireFinite("boundary.reference_angles[" + std::to_string(i) + "]",
                              boundary.referenceAngles[i]);
      }
    }
    if (!damping.joint.empty()) {
      detail::requireSize("damping.joint", static_cast<long>(damping.joint.size()),
                          static_cast<long>(links.size()));
      for (std::size_t i = 0; i < damping.joint.size(); ++i) {
        detail::requireNonNegative("damping.joint[" + std::to_string(i) + "]", damping.joint[i]);
      }
    }
    detail::requireNonNegative("damping.value", damping.value);
    detail::requireFinite("gravity[0]", gravity[0]);
    detail::requireFinite("gravity[1]", gravity[1]);
    if (quadratureRefinement < 1 || quadratureRefinement > 64) {
      throw InvalidParameter("quadrature_refinement must be in 1..64, got " +
                             std::to_string(quadratureRefinement));
    }
  }
};

/// The paper's example arm of Sec. VII (nominal payload), with `modes` modes per link.
/// J_o = rho l^3 / 3 exactly (the paper prints 0.0083).
inline ArmParameters deLucaSiciliano1991Arm(int modes = 2) {
  ArmParameters arm;
  LinkParameters link;
  link.length = 0.5;
  link.density = 0.2;
  link.rigidity = 1.0;
  link.hubMass = 1.0;
  link.hubInertia = 0.1;
  link.modes = modes;
  arm.links = {link, link};
  arm.payload = {0.1, 0.0005};
  return arm;
}

}  // namespace flexlink
