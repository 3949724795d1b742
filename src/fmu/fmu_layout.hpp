// The variables of a flexlink FMU: their value references, names, units and roles, shared by
// modelDescription.xml (written by `flexlink fmu`) and the FMU's binary (fmu_instance.cpp).
// Value reference r is ScalarVariable index r + 1 of modelDescription.xml.
#pragma once

#include <string>
#include <vector>

namespace flexlink::fmu {

/// What a variable is to the FMU.
enum class Role {
  Position,     ///< q_k: a continuous state
  Rate,         ///< qd_k: a continuous state
  DerPosition,  ///< der(q_k) = qd_k
  DerRate,      ///< der(qd_k) = qdd_k (forward dynamics)
  Input,        ///< u_i, the joint torque [N m]
  Output,       ///< tip_x, tip_y, tip_deflection_i, energy
  Parameter,    ///< Co-Simulation's integrator settings, Real: rk4_step, cvode_rtol, ...
  Integrator    ///< Co-Simulation's integrator, an Enumeration (Integer calls)
};

/// The Real parameters, in the order of their value references (Parameter's index).
enum RealParameter { Rk4Step, CvodeRtol, CvodeAtol, CvodeMaxStep, RealParameters };

/// The values of the Enumeration flexlink.Integrator (the integrator parameter).
enum class IntegratorKind { Rk4 = 1, CvodeBdf = 2, CvodeAdams = 3 };

struct Variable {
  unsigned reference;
  std::string name, unit, description;
  Role role;
  int index;  ///< coordinate, joint or output number (0-based) within its role
};

/// Output numbers: tip_x, tip_y, then the tip deflections y_i(l_i), then the energy.
struct Layout {
  int links = 0, coordinates = 0;
  std::vector<Variable> variables;

  unsigned position(int k) const { return static_cast<unsigned>(k); }
  unsigned rate(int k) const { return static_cast<unsigned>(coordinates + k); }
  unsigned derPosition(int k) const { return static_cast<unsigned>(2 * coordinates + k); }
  unsigned derRate(int k) const { return static_cast<unsigned>(3 * coordinates + k); }
  unsigned input(int i) const { return static_cast<unsigned>(4 * coordinates + i); }
  unsigned output(int o) const { return static_cast<unsigned>(4 * coordinates + links + o); }
  int outputs() const { return links + 3; }
  unsigned parameter(int k) const { return output(outputs()) + static_cast<unsigned>(k); }
  unsigned rk4Step() const { return parameter(Rk4Step); }
  unsigned integrator() const { return parameter(RealParameters); }
  std::size_t size() const { return variables.size(); }
};

/// The layout of an arm with `links` joints whose coordinates are named `names`
/// (theta1..thetan, delta1_1.., and theta_m1..theta_mn with elastic joints, as coordinateName).
inline Layout makeLayout(int links, const std::vector<std::string>& names) {
  Layout l;
  l.links = links;
  l.coordinates = static_cast<int>(names.size());
  const auto isMotor = [&](int k) { return names[k].rfind("theta_m", 0) == 0; };
  const bool motors = l.coordinates > 0 && isMotor(l.coordinates - 1);
  const auto isJoint = [&](int k) { return k < links || isMotor(k); };
  const auto add = [&](std::string name, std::string unit, std::string description, Role role,
                       int index) {
    l.variables.push_back({static_cast<unsigned>(l.variables.size()), std::move(name),
                           std::move(unit), std::move(description), role, index});
  };
  for (int k = 0; k < l.coordinates; ++k)
    add(names[k], isJoint(k) ? "rad" : "m",
        isMotor(k)   ? "motor angle"
        : isJoint(k) ? "joint angle"
                     : "deflection coordinate",
        Role::Position, k);
  for (int k = 0; k < l.coordinates; ++k)
    add("d" + names[k], isJoint(k) ? "rad/s" : "m/s", "rate of " + names[k], Role::Rate, k);
  for (int k = 0; k < l.coordinates; ++k)
    add("der(" + names[k] + ")", isJoint(k) ? "rad/s" : "m/s", "", Role::DerPosition, k);
  for (int k = 0; k < l.coordinates; ++k)
    add("der(d" + names[k] + ")", isJoint(k) ? "rad/s2" : "m/s2", "", Role::DerRate, k);
  for (int i = 0; i < links; ++i)
    add("u" + std::to_string(i + 1), "N.m",
        (motors ? "torque of motor " : "torque at joint ") + std::to_string(i + 1), Role::Input, i);
  add("tip_x", "m", "tip position", Role::Output, 0);
  add("tip_y", "m", "tip position", Role::Output, 1);
  for (int i = 0; i < links; ++i)
    add("tip_deflection" + std::to_string(i + 1), "m",
        "deflection y_" + std::to_string(i + 1) + "(l) at the tip of link " + std::to_string(i + 1),
        Role::Output, 2 + i);
  add("energy", "J", "kinetic + elastic + gravitational energy", Role::Output, 2 + links);
  add("rk4_step", "s", "Co-Simulation, rk4: the fixed step of RK4 inside doStep", Role::Parameter,
      Rk4Step);
  add("cvode_rtol", "",
      "Co-Simulation, cvode_*: CVODE's relative tolerance (fmi2SetupExperiment's "
      "tolerance if defined)",
      Role::Parameter, CvodeRtol);
  add("cvode_atol", "", "Co-Simulation, cvode_*: CVODE's absolute tolerance", Role::Parameter,
      CvodeAtol);
  add("cvode_max_step", "s", "Co-Simulation, cvode_*: CVODE's largest step (0: no limit)",
      Role::Parameter, CvodeMaxStep);
  add("integrator", "", "Co-Simulation: the integrator inside doStep", Role::Integrator, 0);
  return l;
}

}  // namespace flexlink::fmu
