// Simulation: RK4 and CVODE on the paper's Sec. VII runs (Figs. 5-10), energy, stiffness,
// failures, and a controller in the loop.
#include <algorithm>
#include <catch2/catch.hpp>
#include <map>

#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/paper_runs.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "support.hpp"

using namespace flexlink;
using PaperArm = Arm<2, 2>;
using V = PaperArm::Vector;

namespace {

struct RunResult {
  Trajectory<PaperArm> rk4, rk4Half, rk4Quarter, cvode;
};

PaperArm armFor(const PaperRun& run) {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.damping = run.damping();
  return PaperArm(p);
}

// The six runs, each with RK4 at 1, 0.5 and 0.25 ms and a tight CVODE (Adams) reference.
const std::map<std::string, RunResult>& paperResults() {
  static const std::map<std::string, RunResult> results = [] {
    std::map<std::string, RunResult> out;
    for (const PaperRun& run : paperRuns()) {
      const PaperArm arm = armFor(run);
      const auto input = run.input();
      RunResult r;
      for (auto [dt, target] :
           {std::pair{1e-3, &r.rk4}, {5e-4, &r.rk4Half}, {2.5e-4, &r.rk4Quarter}}) {
        Rk4Options o;
        o.step = dt;
        o.outputStep = 1e-3;
        simulateRk4(arm, run.q0, V::Zero(), input, o, *target);
      }
      CvodeOptions c;
      c.method = CvodeOptions::Method::Adams;
      c.relativeTolerance = 1e-12;
      c.absoluteTolerance = 1e-14;
      simulateCvode(arm, run.q0, V::Zero(), input, c, r.cvode, input.discontinuities());
      out.emplace(run.name, std::move(r));
    }
    return out;
  }();
  return results;
}

double maxDifference(const Trajectory<PaperArm>& a, const Trajectory<PaperArm>& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
    worst = std::max(worst, (a.q[k] - b.q[k]).cwiseAbs().maxCoeff());
  return worst;
}

// Largest |delta| of link i's coordinates over samples with t in [from, to].
double deflectionAmplitude(const Trajectory<PaperArm>& tr, int link, double from = 0.0,
                           double to = 1e9) {
  double worst = 0.0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    if (tr.time[k] < from || tr.time[k] > to) continue;
    worst = std::max(worst, tr.q[k].segment<2>(2 + 2 * link).cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace

TEST_CASE("Fig. 5: strong vibration coupling from link 2 to link 1", "[simulation][paper]") {
  const auto& r = paperResults().at("fig5");
  const double link1 = deflectionAmplitude(r.rk4, 0), link2 = deflectionAmplitude(r.rk4, 1);
  INFO("max |delta_1j| = " << link1 << ", max |delta_2j| = " << link2);
  CHECK(link1 > 0.3 * link2);  // link 1 starts undeformed and reaches ~ link 2's amplitude
}

TEST_CASE("Fig. 6: link-2 deflections about two orders of magnitude below link 1's",
          "[simulation][paper]") {
  const auto& r = paperResults().at("fig6");
  const double ratio = deflectionAmplitude(r.rk4, 1) / deflectionAmplitude(r.rk4, 0);
  INFO("max |delta_2j| / max |delta_1j| = " << ratio);
  CHECK(ratio > 1e-3);
  CHECK(ratio < 5e-2);
}

TEST_CASE("Figs. 7-8: damping makes vibrations decay and leaves a net bias",
          "[simulation][paper]") {
  for (const char* name : {"fig7", "fig8"}) {
    const auto& damped = paperResults().at(name);
    const auto& free = paperResults().at(std::string(name) == "fig7" ? "fig5" : "fig6");
    const double early = std::max(deflectionAmplitude(damped.rk4, 0, 0.0, 0.5),
                                  deflectionAmplitude(damped.rk4, 1, 0.0, 0.5));
    const double late = std::max(deflectionAmplitude(damped.rk4, 0, 1.5, 2.0),
                                 deflectionAmplitude(damped.rk4, 1, 1.5, 2.0));
    const double lateFree = std::max(deflectionAmplitude(free.rk4, 0, 1.5, 2.0),
                                     deflectionAmplitude(free.rk4, 1, 1.5, 2.0));
    const V& initial = damped.rk4.q.front();
    const V& final = damped.rk4.q.back();
    INFO(name << ": early " << early << ", late " << late << " (undamped late " << lateFree
              << "), final q " << final.transpose());
    CHECK(late < 0.05 * early);
    CHECK(late < 0.05 * lateFree);
    CHECK((final.head<2>() - initial.head<2>()).cwiseAbs().maxCoeff() > 5e-3);  // net bias
    CHECK(damped.rk4.qd.back().cwiseAbs().maxCoeff() <
          0.05 * (final.head<2>() - initial.head<2>()).cwiseAbs().maxCoeff() + 1e-3);
  }
}

TEST_CASE("Figs. 9-10: bang-bang input excites coupled vibrations that damping smooths",
          "[simulation][paper]") {
  const auto& free = paperResults().at("fig9");
  const auto& damped = paperResults().at("fig10");
  const double link1 = deflectionAmplitude(free.rk4, 0), link2 = deflectionAmplitude(free.rk4, 1);
  INFO("fig9 max |delta_1j| = " << link1 << ", |delta_2j| = " << link2);
  CHECK(link1 > 0.1);   // large compared with the 0.1 initial deformations of Figs. 5-6
  CHECK(link2 > 0.01);  // both links vibrate
  const double residualFree = std::max(deflectionAmplitude(free.rk4, 0, 1.5, 2.0),
                                       deflectionAmplitude(free.rk4, 1, 1.5, 2.0));
  const double residualDamped = std::max(deflectionAmplitude(damped.rk4, 0, 1.5, 2.0),
                                         deflectionAmplitude(damped.rk4, 1, 1.5, 2.0));
  INFO("residual vibration after the input: " << residualFree << " undamped, " << residualDamped
                                              << " damped");
  CHECK(residualDamped < 0.1 * residualFree);
}

TEST_CASE("RK4 and CVODE run on the evaluation plan they are given", "[simulation][plan]") {
  const PaperRun run = paperRuns()[4];  // Fig. 9: bang-bang input
  const PaperArm arm = armFor(run);
  REQUIRE(arm.usesGeneratedKernel());
  const auto input = run.input();
  Rk4Options o;
  o.duration = 1.0;
  o.outputStep = 1e-2;
  Trajectory<PaperArm> kernel, table, composite;
  simulateRk4(arm, run.q0, V::Zero(), input, o, kernel);
  simulateRk4<plan::Table>(arm, run.q0, V::Zero(), input, o, table);
  simulateRk4<plan::Composite>(arm, run.q0, V::Zero(), input, o, composite);
  REQUIRE(table.size() == kernel.size());
  REQUIRE(composite.size() == kernel.size());
  // the same B and h to rounding, so the same trajectory to rounding (deflections ~1e-3 m)
  CHECK(maxDifference(kernel, table) < 1e-11);
  CHECK(maxDifference(kernel, composite) < 1e-11);
  CHECK(maxDifference(kernel, table) > 0.0);  // (another evaluation did run)
  // a plan that cannot serve the arm is refused before the run
  CHECK_THROWS_AS(simulateRk4<plan::Nonlinear>(arm, run.q0, V::Zero(), input, o, table),
                  InvalidParameter);
  CvodeOptions c;
  c.duration = 1.0;
  c.outputStep = 1e-2;
  c.relativeTolerance = 1e-10;
  c.absoluteTolerance = 1e-12;
  Trajectory<PaperArm> cvodeKernel, cvodeTable;
  simulateCvode(arm, run.q0, V::Zero(), input, c, cvodeKernel, input.discontinuities());
  simulateCvode<plan::Table>(arm, run.q0, V::Zero(), input, c, cvodeTable, input.discontinuities());
  REQUIRE(cvodeTable.size() == cvodeKernel.size());
  CHECK(maxDifference(cvodeKernel, cvodeTable) < 1e-8);
  CHECK_THROWS_AS(simulateCvode<plan::Nonlinear>(arm, run.q0, V::Zero(), input, c, cvodeTable),
                  InvalidParameter);
}

namespace {
// RK4 as written in the paper's terms, every stage through the by-value forward dynamics.
template <class ArmT, class Input>
void referenceRk4Step(const ArmT& arm, Input&& input, double t, double dt, bool held,
                      typename ArmT::Vector& q, typename ArmT::Vector& qd) {
  using Vec = typename ArmT::Vector;
  typename ArmT::JointVector u = input(t, q, qd);
  const auto f = [&](double time, const Vec& x, const Vec& v) -> Vec {
    if (!held) u = input(time, x, v);
    return forwardDynamics(arm, x, v, u);
  };
  const Vec k1 = f(t, q, qd);
  const Vec v2 = qd + 0.5 * dt * k1;
  const Vec k2 = f(t + 0.5 * dt, q + 0.5 * dt * qd, v2);
  const Vec v3 = qd + 0.5 * dt * k2;
  const Vec k3 = f(t + 0.5 * dt, q + 0.5 * dt * v2, v3);
  const Vec v4 = qd + dt * k3;
  const Vec k4 = f(t + dt, q + dt * v3, v4);
  q += (dt / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4);
  qd += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

template <class Vec>
double relativeDifference(const Vec& a, const Vec& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

// simulateRk4 and rk4Step against referenceRk4Step: for an arm evaluated by its kernel the
// stages form their position terms a stage ahead (and simulateRk4 a step ahead), which must not
// change what is computed.
template <class ArmT>
void checkStagesAhead(const ArmT& arm, bool held) {
  using Vec = typename ArmT::Vector;
  using JV = typename ArmT::JointVector;
  const int n = ArmT::Traits::links;
  const auto input = [](double t, const Vec& q, const Vec& qd) {
    return JV(JV::Constant(0.3 * std::sin(7.0 * t)) - 0.5 * q.template head<n>() -
              0.1 * qd.template head<n>());
  };
  Vec q0 = Vec::LinSpaced(0.4, -0.3) * 0.02;  // (deflections of centimetres)
  q0.template head<n>() = JV::LinSpaced(0.4, -0.3);
  const Vec qd0 = Vec::LinSpaced(-0.5, 0.7) * 0.1;
  Rk4Options o;
  o.duration = 0.2;
  o.holdInput = held;
  Trajectory<ArmT> run;
  simulateRk4(arm, q0, qd0, input, o, run);
  Vec q = q0, qd = qd0, qs = q0, qds = qd0;
  Rk4Data<ArmT> data(arm);
  const InputSampling sampling = held ? InputSampling::Held : InputSampling::EveryStage;
  double worst = 0.0, worstStep = 0.0;
  for (std::size_t k = 1; k < run.size(); ++k) {
    const double t = run.time[k - 1];
    referenceRk4Step(arm, input, t, o.step, held, q, qd);
    worst = std::max({worst, relativeDifference(run.q[k], q), relativeDifference(run.qd[k], qd)});
    // rk4Step from a position the step before did not produce (a user's loop may move the arm
    // between steps): nothing of the last step may be reused
    qs = q + Vec::Constant(1e-3 * static_cast<double>(k % 3));
    qds = qd;
    Vec qr = qs, qdr = qds;
    REQUIRE(rk4Step(arm, data, input, t, o.step, qs, qds, sampling));
    referenceRk4Step(arm, input, t, o.step, held, qr, qdr);
    worstStep = std::max({worstStep, relativeDifference(qs, qr), relativeDifference(qds, qdr)});
  }
  REQUIRE(run.size() == 201);
  // (the same operations in another order of the program: equal but for the compiler's freedom
  // to fuse a multiply-add in one place and not in the other)
  CHECK(worst < 1e-13);
  CHECK(worstStep < 1e-13);
  CHECK(run.q.back().allFinite());
}
}  // namespace

TEST_CASE("RK4 with position terms a stage ahead equals RK4 through forward dynamics",
          "[simulation][rk4]") {
  ArmParameters p = deLucaSiciliano1991Arm();
  const PaperArm paper(p);
  REQUIRE(detail::splitsForwardDynamics<plan::Automatic>(paper));
  for (const bool held : {true, false}) {
    checkStagesAhead(paper, held);
  }
  // gravity (g(q) with the position terms) and damping in the right-hand side
  p.gravity = {0.0, -9.81};
  p.damping = Damping{{}, Damping::Structural::ModalRatio, 0.02};
  checkStagesAhead(PaperArm(p), false);
  // one link (no Schur complement: B is the constant block) and three links
  ArmParameters one = deLucaSiciliano1991Arm(3);
  one.links.resize(1);
  checkStagesAhead(Arm<1, 3>(one), true);
  ArmParameters three = deLucaSiciliano1991Arm(1);
  three.links.resize(3, three.links.front());
  checkStagesAhead(Arm<3, 1>(three), false);
  // the nonlinear model keeps the stages through forward dynamics (its recursion gives B and h
  // together)
  ArmParameters nonlinear = deLucaSiciliano1991Arm();
  nonlinear.model = ArmModel::Nonlinear;
  const PaperArm nonlinearArm(nonlinear);
  CHECK_FALSE(detail::splitsForwardDynamics<plan::Automatic>(nonlinearArm));
  checkStagesAhead(nonlinearArm, true);
}

TEST_CASE("undamped free motion conserves energy", "[simulation][energy]") {
  const auto& fig5 = paperResults().at("fig5");
  const auto& fig6 = paperResults().at("fig6");
  WARN("RK4 1 ms energy drift: fig5 " << fig5.rk4.relativeEnergyDrift() << ", fig6 "
                                      << fig6.rk4.relativeEnergyDrift()
                                      << "; 0.5 ms: " << fig5.rk4Half.relativeEnergyDrift() << ", "
                                      << fig6.rk4Half.relativeEnergyDrift());
  CHECK(fig5.rk4.relativeEnergyDrift() < 1e-5);
  // fig6 excites the 29 Hz coupled mode: RK4 at 1 ms loses 5.8e-5 of the energy, as
  // |R(i w dt)|^2 = 1 - (w dt)^6 / 72 predicts; halving dt gains the expected ~2^5-2^6.
  CHECK(fig6.rk4.relativeEnergyDrift() < 1e-4);
  CHECK(fig6.rk4Half.relativeEnergyDrift() < 1e-5);
  CHECK(fig6.rk4.relativeEnergyDrift() > 16 * fig6.rk4Half.relativeEnergyDrift());
  // CVODE at rtol 1e-10 (Adams; the reference above is 1e-12)
  for (const char* name : {"fig5", "fig6"}) {
    const PaperRun run = paperRuns()[std::string(name) == "fig5" ? 0 : 1];
    const PaperArm arm = armFor(run);
    Trajectory<PaperArm> tr;
    CvodeOptions c;
    c.method = CvodeOptions::Method::Adams;
    c.relativeTolerance = 1e-10;
    c.absoluteTolerance = 1e-12;
    simulateCvode(arm, run.q0, V::Zero(), ZeroTorque<2>{}, c, tr);
    INFO(name << " CVODE rtol 1e-10 drift " << tr.relativeEnergyDrift());
    CHECK(tr.relativeEnergyDrift() < 1e-8);
  }
  // after the bang-bang input stops (t >= 1 s) energy is constant again
  const auto& fig9 = paperResults().at("fig9").cvode;
  const double atStop = fig9.energy[1000];
  for (std::size_t k = 1000; k < fig9.size(); ++k)
    CHECK(std::abs(fig9.energy[k] - atStop) < 1e-8 * atStop);
}

TEST_CASE("with damping and input the power balance dE/dt = -qd^T D qd + u^T qd holds",
          "[simulation][energy]") {
  for (const char* name : {"fig7", "fig9", "fig10"}) {
    const PaperRun run = [&] {
      for (const auto& r : paperRuns())
        if (r.name == name) return r;
      return paperRuns().front();
    }();
    const PaperArm arm = armFor(run);
    Trajectory<PaperArm> tr;
    Rk4Options o;
    o.step = 2.5e-4;  // output every step: the trapezoidal rule below is then O(dt^2) exact
    simulateRk4(arm, run.q0, V::Zero(), run.input(), o, tr);
    double work = 0.0, worst = 0.0, scale = 0.0;
    for (std::size_t k = 1; k < tr.size(); ++k) {
      auto power = [&](std::size_t i, const Eigen::Vector2d& u) {
        return -tr.qd[i].dot(arm.damping() * tr.qd[i]) + u.dot(tr.qd[i].head<2>());
      };
      const Eigen::Vector2d u = tr.u[k - 1];  // held over [t_{k-1}, t_k)
      work += 0.5 * (tr.time[k] - tr.time[k - 1]) * (power(k - 1, u) + power(k, u));
      worst = std::max(worst, std::abs(tr.energy[k] - tr.energy[0] - work));
      scale = std::max(scale, std::abs(tr.energy[k] - tr.energy[0]));
    }
    INFO(name << ": max |E - E0 - integral of power| = " << worst << " of " << scale);
    CHECK(worst < 1e-4 * scale);
  }
}

TEST_CASE("RK4 converges to CVODE at fourth order on the paper's runs", "[simulation]") {
  for (const auto& [name, r] : paperResults()) {
    const double e1 = maxDifference(r.rk4, r.cvode), e2 = maxDifference(r.rk4Half, r.cvode),
                 e4 = maxDifference(r.rk4Quarter, r.cvode);
    WARN(name << ": max |q_rk4 - q_cvode| at 1 ms " << e1 << ", 0.5 ms " << e2 << ", 0.25 ms "
              << e4);
    CHECK(e1 < 2e-4);
    CHECK(e4 < 1e-6);
    if (e2 > 1e-9) CHECK(e1 / e2 > 10.0);  // 2^4 = 16 for a fourth-order method
  }
}

TEST_CASE("CvodeStepper: co-simulation steps with held inputs reproduce the paper's runs",
          "[simulation][cvode]") {
  // Fig. 9's bang-bang torque changes at 0.5 s and 1 s, both communication points of a 10 ms
  // step: holding the input over each step is then the same input, and the stepper must follow
  // the tight Adams reference to its own tolerance.
  const std::vector<PaperRun> runs = paperRuns();
  for (const char* name : {"fig9", "fig10"}) {
    const PaperRun& run =
        *std::find_if(runs.begin(), runs.end(), [&](const PaperRun& r) { return r.name == name; });
    const PaperArm arm = armFor(run);
    const auto input = run.input();
    const Trajectory<PaperArm>& reference = paperResults().at(name).cvode;
    CvodeOptions c;
    c.relativeTolerance = 1e-10;
    c.absoluteTolerance = 1e-12;
    CvodeStepper<PaperArm> stepper(arm, c, run.q0, V::Zero());
    double worst = 0.0;
    for (int k = 1; k <= 200; ++k) {
      stepper.setInput(input(stepper.time(), stepper.q(), stepper.qd()));
      stepper.step(0.01);
      const std::size_t sample = static_cast<std::size_t>(10 * k);  // reference at 1 ms
      REQUIRE(reference.time[sample] == Approx(stepper.time()).margin(1e-12));
      worst = std::max(worst, (stepper.q() - reference.q[sample]).cwiseAbs().maxCoeff());
    }
    WARN(name << ": max |q_stepper - q_reference| over 200 steps of 10 ms: " << worst);
    CHECK(worst < 1e-7);
    CHECK(stepper.time() == Approx(2.0).margin(1e-12));
  }
  const PaperArm arm = armFor(paperRuns().front());
  CvodeStepper<PaperArm> stepper(arm, CvodeOptions{}, V::Zero(), V::Zero());
  CHECK_THROWS_AS(stepper.step(0.0), InvalidParameter);
  CHECK_THROWS_AS(stepper.setInput(Eigen::VectorXd::Zero(3)), DimensionMismatch);
  CvodeOptions bad;
  bad.relativeTolerance = -1.0;
  CHECK_THROWS_WITH(CvodeStepper<PaperArm>(arm, bad, V::Zero(), V::Zero()),
                    Catch::Contains("cvode.rtol"));
}

TEST_CASE("CvodeStepper restarts CVODE only where the input changed", "[simulation][cvode]") {
  // A free run stepped at 10 ms with the (unchanged) input set before every step against one
  // 2 s step, and against a run whose input changes by 1e-12 N m at every point: a restart
  // begins again at order 1 with a small step, so restarting at every point costs many steps.
  const PaperArm arm = armFor(paperRuns().front());
  const V q0 = paperRuns().front().q0;
  CvodeOptions c;
  c.relativeTolerance = 1e-8;
  CvodeStepper<PaperArm> stepped(arm, c, q0, V::Zero()), once(arm, c, q0, V::Zero());
  for (int k = 0; k < 200; ++k) {
    stepped.setInput(Eigen::Vector2d::Zero());
    stepped.step(0.01);
  }
  once.step(2.0);
  CHECK((stepped.q() - once.q()).cwiseAbs().maxCoeff() < 1e-6);
  CvodeStepper<PaperArm> restarted(arm, c, q0, V::Zero());
  for (int k = 0; k < 200; ++k) {
    restarted.setInput(Eigen::Vector2d::Constant(k % 2 ? 1e-12 : 0.0));
    restarted.step(0.01);
  }
  const long once_ = once.stats().steps, stepped_ = stepped.stats().steps,
             restarted_ = restarted.stats().steps;
  WARN("CVODE steps: one step " << once_ << ", 200 steps " << stepped_ << ", 200 restarts "
                                << restarted_);
  // the stop times cut a step short at each point, but there is no restart's ramp
  CHECK(stepped_ < 1.25 * once_);
  CHECK(restarted_ > 1.5 * stepped_);
}

TEST_CASE("a stiff arm: CVODE BDF needs far fewer evaluations than RK4", "[simulation][stiff]") {
  // Two links, ten modes each, modal damping 2%: clamped modes above 1 kHz and, with the joints
  // free, a strongly damped direction of tiny inertia (link 1 bending under a still tip) that
  // puts the spectral radius of the linearised system near 8e4 1/s.
  ArmParameters p = deLucaSiciliano1991Arm(10);
  p.damping = Damping{{}, Damping::Structural::ModalRatio, 0.02};
  const Arm<2, 10> arm(p);
  const double fmax = arm.modeSet(1).frequencyHz()(9);
  INFO("highest clamped frequency " << fmax << " Hz");
  REQUIRE(fmax > 1000.0);
  using SV = Arm<2, 10>::Vector;
  const auto input = TorqueProfile<2>::bangBang(Eigen::Vector2d(0.02, 0.02), 0.5, 1.0);
  Trajectory<Arm<2, 10>> reference, bdf, rk4, unstable;
  CvodeOptions tight;
  tight.relativeTolerance = 1e-10;
  tight.absoluteTolerance = 1e-12;
  tight.jacobian = CvodeOptions::Jacobian::Structured;
  simulateCvode(arm, SV::Zero(), SV::Zero(), input, tight, reference, input.discontinuities());
  CvodeOptions loose;
  loose.relativeTolerance = 1e-6;
  loose.absoluteTolerance = 1e-9;
  simulateCvode(arm, SV::Zero(), SV::Zero(), input, loose, bdf, input.discontinuities());
  auto error = [&](const Trajectory<Arm<2, 10>>& tr) {
    double worst = 0.0;
    for (std::size_t k = 0; k < tr.size(); ++k)
      worst = std::max(worst, (tr.q[k] - reference.q[k]).cwiseAbs().maxCoeff());
    return worst;
  };
  Rk4Options o;
  o.step = 2.5e-5;  // |lambda_max| dt = 2.0 < 2.78: stable
  o.outputStep = 1e-3;
  simulateRk4(arm, SV::Zero(), SV::Zero(), input, o, rk4);
  WARN("stiff 2x10: BDF rtol 1e-6: " << bdf.stats.rhsEvaluations << " RHS evaluations ("
                                     << bdf.stats.steps << " steps, "
                                     << bdf.stats.jacobianEvaluations << " Jacobians), max error "
                                     << error(bdf) << "; RK4 at 25 us: " << rk4.stats.rhsEvaluations
                                     << " RHS evaluations, max error " << error(rk4));
  CHECK(error(bdf) < 1e-5);
  CHECK(error(rk4) < 1e-5);
  CHECK(bdf.stats.rhsEvaluations * 5 < rk4.stats.rhsEvaluations);
  // RK4 at the paper's 1 ms is unstable here
  o.step = 1e-3;
  CHECK_THROWS_AS(simulateRk4(arm, SV::Zero(), SV::Zero(), input, o, unstable), IntegrationError);
  CHECK(unstable.size() >= 1);  // the samples before the blow-up are kept
}

TEST_CASE("CVODE failures surface as IntegrationError with the time reached",
          "[simulation][errors]") {
  const PaperRun run = paperRuns()[0];
  const PaperArm arm = armFor(run);
  Trajectory<PaperArm> tr;
  CvodeOptions c;
  c.maxSteps = 20;
  c.relativeTolerance = 1e-12;
  try {
    simulateCvode(arm, run.q0, V::Zero(), ZeroTorque<2>{}, c, tr);
    FAIL("expected IntegrationError");
  } catch (const IntegrationError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find("CV_TOO_MUCH_WORK") != std::string::npos);
    CHECK(std::string(e.what()).find("at t = ") != std::string::npos);
    CHECK(e.time() > 0.0);
    CHECK(e.time() < 2.0);
    CHECK(tr.size() >= 1);
    CHECK(tr.time.back() <= e.time());
  }
  // a controller that returns NaN after 0.3 s: non-finite state, results up to then kept
  auto broken = [](double t, const V&, const V&) {
    return Eigen::Vector2d(t > 0.3 ? NAN : 0.0, 0.0);
  };
  Trajectory<PaperArm> rk;
  CHECK_THROWS_WITH(simulateRk4(arm, run.q0, V::Zero(), broken, Rk4Options{}, rk),
                    Catch::Contains("non-finite") && Catch::Contains("0.30"));
  CHECK(rk.time.back() == Approx(0.301).margin(1e-9));  // the last finite sample
  Trajectory<PaperArm> cv;
  CHECK_THROWS_AS(simulateCvode(arm, run.q0, V::Zero(), broken, CvodeOptions{}, cv),
                  IntegrationError);
  CHECK(cv.time.back() <= 0.301);
  CHECK(cv.time.back() >= 0.29);
  CHECK_THROWS_AS(
      simulateRk4(arm, Eigen::VectorXd::Zero(5), V::Zero(), ZeroTorque<2>{}, Rk4Options{}, rk),
      DimensionMismatch);
}

TEST_CASE("a joint PD controller with tip-deflection feedback runs in the loop",
          "[simulation][control]") {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.damping = Damping{{}, Damping::Structural::SqrtStiffness, 0.1};
  const PaperArm arm(p);
  const Eigen::Vector2d target(0.5, -0.3);
  // u = Kp (theta_d - theta) - Kd theta_dot - Kf d/dt y_i(l_i), sampled at 1 kHz (RK4 holds u)
  auto controllerWith = [&](double kf) {
    return [&arm, &target, kf](double, const V& q, const V& qd) {
      const Eigen::Vector2d deflectionRate(arm.tipValues().segment<2>(2).dot(qd.segment<2>(2)),
                                           arm.tipValues().segment<2>(4).dot(qd.segment<2>(4)));
      return Eigen::Vector2d(2.0 * (target - q.head<2>()) - 0.4 * qd.head<2>() -
                             kf * deflectionRate);
    };
  };
  Trajectory<PaperArm> tr, plain;
  Rk4Options o;
  o.duration = 10.0;
  simulateRk4(arm, V::Zero(), V::Zero(), controllerWith(2.0), o, tr);
  simulateRk4(arm, V::Zero(), V::Zero(), controllerWith(0.0), o, plain);
  const double residual = tr.q.back().tail<4>().cwiseAbs().maxCoeff();
  const double residualPlain = plain.q.back().tail<4>().cwiseAbs().maxCoeff();
  INFO("final joints " << tr.q.back().head<2>().transpose() << ", residual deflection " << residual
                       << " (without tip feedback " << residualPlain << ")");
  CHECK((tr.q.back().head<2>() - target).cwiseAbs().maxCoeff() < 2e-3);
  CHECK(residual < residualPlain / 3);
  Trajectory<PaperArm> cv;
  CvodeOptions c;
  c.duration = 10.0;
  simulateCvode(arm, V::Zero(), V::Zero(), controllerWith(2.0), c, cv);
  CHECK((cv.q.back().head<2>() - target).cwiseAbs().maxCoeff() < 5e-3);
}

TEST_CASE("torque profiles", "[simulation][inputs]") {
  using P = TorqueProfile<2>;
  const auto bang = P::bangBang(Eigen::Vector2d(0.2, -0.1), 0.5, 1.0);
  CHECK(bang(0.0)(0) == 0.2);
  CHECK(bang(0.4999)(1) == -0.1);
  CHECK(bang(0.5)(0) == -0.2);
  CHECK(bang(1.0)(0) == 0.0);
  const auto table = P::table(
      {0.0, 1.0, 2.0}, {Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4), Eigen::Vector2d(0, 0)});
  CHECK(table(-0.1)(0) == 0.0);
  CHECK(table(0.5)(1) == 2.0);
  CHECK(table(1.0)(0) == 3.0);
  CHECK(table(5.0)(0) == 0.0);
  const auto sine = P::sinusoid(Eigen::Vector2d(1, 0), 2.0, 0.0, Eigen::Vector2d(0.5, 0.5));
  CHECK(sine(0.125)(0) == Approx(1.5));
  CHECK(sine(0.125)(1) == Approx(0.5));
  CHECK_THROWS_WITH(P::table({0.0, 0.0}, {Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4)}),
                    Catch::Contains("increase"));
  CHECK_THROWS_WITH(P::bangBang(Eigen::Vector2d(0.2, 0.2), 0.5, 0.4), Catch::Contains("stop_time"));
  CHECK_THROWS_WITH(P::constant(Eigen::Vector2d(NAN, 0)), Catch::Contains("torque.value[0]"));
}
