// The YAML arm-file reader against the C++ definitions: the shipped example of the paper's arm
// is the arm of deLucaSiciliano1991Arm() and its scenarios are paperRuns(); the setup-time
// conditioning check the reader's users rely on.
#include <catch2/catch.hpp>
#include <string>

#include "flexlink/flexlink.hpp"
#include "flexlink/io/arm_file.hpp"
#include "flexlink/simulate/paper_runs.hpp"

using namespace flexlink;

TEST_CASE("the example YAML is the C++ deLucaSiciliano1991Arm() with the paper's runs",
          "[arm_file][paper]") {
  const tools::ArmFile file =
      tools::readArmFile(std::string(FLEXLINK_EXAMPLES) + "/de_luca_siciliano_1991.yaml");
  const ArmParameters expected = deLucaSiciliano1991Arm();
  REQUIRE(file.arm.links.size() == expected.links.size());
  for (std::size_t i = 0; i < expected.links.size(); ++i) {
    INFO("link " << i);
    CHECK(file.arm.links[i].length == expected.links[i].length);
    CHECK(file.arm.links[i].density == expected.links[i].density);
    CHECK(file.arm.links[i].rigidity == expected.links[i].rigidity);
    CHECK(file.arm.links[i].hubMass == expected.links[i].hubMass);
    CHECK(file.arm.links[i].hubInertia == expected.links[i].hubInertia);
    CHECK(file.arm.links[i].modes == expected.links[i].modes);
  }
  CHECK(file.arm.payload.mass == expected.payload.mass);
  CHECK(file.arm.payload.inertia == expected.payload.inertia);
  CHECK(file.arm.boundary.firstMoment == expected.boundary.firstMoment);
  CHECK(file.arm.boundary.referenceAngles.empty());
  CHECK(file.arm.gravity == expected.gravity);
  CHECK(file.defaultScenario == "fig9");

  const std::vector<PaperRun> runs = paperRuns();
  REQUIRE(file.scenarios.size() == runs.size());
  for (const PaperRun& run : runs) {
    INFO(run.name);
    const tools::Scenario& s = file.scenario(run.name);
    CHECK(s.q0 == Eigen::VectorXd(run.q0));
    CHECK(s.qd0 == Eigen::VectorXd::Zero(6));
    CHECK(s.duration == 2.0);
    CHECK(s.integrator == tools::Scenario::Integrator::Rk4);
    CHECK(s.step == 1e-3);
    CHECK(s.damping.structural == run.damping().structural);
    CHECK(s.damping.value == run.damping().value);
    CHECK(s.damping.joint.empty());
    CHECK(s.torque.has_value() == run.bangBang);
    if (s.torque) {
      for (double t : {0.0, 0.25, 0.5, 0.75, 1.0, 1.5}) {
        CHECK(Eigen::VectorXd((*s.torque)(t)) == Eigen::VectorXd(run.input()(t)));
      }
    }
  }
}

TEST_CASE("setup errors are located at the link they name", "[arm_file]") {
  const tools::ArmFile file = tools::readArmText(
      "name: two links\nlinks:\n  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1}\n"
      "  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1}\n",
      "arm.yaml");
  CHECK(file.located("links[1].modes: something") == "arm.yaml:4:5: links[1].modes: something");
  CHECK(file.located("links[0]: x") == "arm.yaml:3:5: links[0]: x");
  CHECK(file.located("links[7]: x") == "arm.yaml:1:1: links[7]: x");  // no such link
  CHECK(file.located("B is singular") == "arm.yaml:1:1: B is singular");
}

TEST_CASE("conditioning: well-posed arms pass, numerically singular ones are named",
          "[conditioning]") {
  const DynamicArm paper(deLucaSiciliano1991Arm());
  const ConditioningReport good = conditioning(paper);
  INFO("orthogonality " << good.orthogonalityError << ", eigenvalues " << good.minEigenvalue
                        << " .. " << good.maxEigenvalue);
  CHECK(good.wellConditioned());
  CHECK(good.orthogonalityError < 1e-10);
  CHECK(good.minEigenvalue > 0.0);
  CHECK(good.reason().empty());
  CHECK_NOTHROW(requireWellConditioned(paper));
  // Ten modes per link: the smallest eigenvalue is small (2e-7) but well resolved.
  CHECK(conditioning(DynamicArm(deLucaSiciliano1991Arm(10))).wellConditioned());

  ArmParameters singular = deLucaSiciliano1991Arm(1);
  for (auto& link : singular.links) {
    link.length = 0.1;
    link.density = 0.001;
    link.hubMass = link.hubInertia = 0.0;
  }
  singular.payload = {0.0, 1000.0};  // 1e12 times rho l^3: B(0) indefinite in double precision
  const DynamicArm bad(singular);
  const ConditioningReport report = conditioning(bad);
  CHECK_FALSE(report.wellConditioned());
  CHECK(report.eigenvalueRatio() < ConditioningReport::minEigenvalueRatio);
  CHECK_THROWS_WITH(requireWellConditioned(bad), Catch::Contains("numerically singular"));

  ArmParameters skewed;
  skewed.links = {LinkParameters{0.001, 0.001, 1.0, 0.0, 0.0, 20, {}}};
  skewed.payload = {0.0, 1000.0};
  const ConditioningReport shapes = conditioning(DynamicArm(skewed));
  CHECK(shapes.worstLink == 0);
  CHECK(shapes.orthogonalityError > ConditioningReport::maxOrthogonalityError);
  CHECK_THROWS_WITH(requireWellConditioned(DynamicArm(skewed)),
                    Catch::Contains("links[0]") && Catch::Contains("not orthogonal"));
}

TEST_CASE("links[i].joint reads every value, with the defaults of JointParameters",
          "[arm_file][joints]") {
  const tools::ArmFile file = tools::readArmText(
      "links:\n"
      "  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1,\n"
      "     joint: {stiffness: 80, damping: 0.1, motor_inertia: 3.0e-5, gear_ratio: 100,\n"
      "             friction: {viscous: 1.0e-4, coulomb: 0.002, smoothing: 0.2}}}\n"
      "  - {length: 0.4, density: 0.2, rigidity: 1, modes: 0,\n"
      "     joint: {stiffness: 20, motor_inertia: 1.0e-5}}\n"
      "rotor_coupling: reduced\n",
      "joints.yaml");
  REQUIRE(file.elasticJoints());
  CHECK(file.linkCoordinates() == 3);
  CHECK(file.coordinates() == 5);
  CHECK(file.arm.rotorCoupling == RotorCoupling::Reduced);
  const JointParameters& a = *file.arm.links[0].joint;
  CHECK(a.stiffness == 80.0);
  CHECK(a.damping == 0.1);
  CHECK(a.motorInertia == 3.0e-5);
  CHECK(a.gearRatio == 100.0);
  CHECK(a.friction.viscous == 1.0e-4);
  CHECK(a.friction.coulomb == 0.002);
  CHECK(a.friction.smoothing == 0.2);
  const JointParameters& b = *file.arm.links[1].joint;
  const JointParameters defaults;
  CHECK(b.damping == defaults.damping);
  CHECK(b.gearRatio == defaults.gearRatio);
  CHECK(b.friction.smoothing == defaults.friction.smoothing);
  // a scenario's state has the motor angles: N + n entries
  CHECK_THROWS_WITH(tools::readArmText("links:\n  - {length: 0.5, density: 0.2, rigidity: 1, "
                                       "modes: 1, joint: {stiffness: 80, motor_inertia: 1.0e-5}}\n"
                                       "scenarios:\n  s: {initial: {q: [0, 0]}}\n",
                                       "short.yaml"),
                    Catch::Contains("short.yaml:4:") && Catch::Contains("expected 3 numbers"));
}
