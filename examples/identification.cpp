// Identification of the paper's arm from simulated data through the parameter regressor
// B qdd + h + K q + D qd = Y(q, qd, qdd) pi (flexlink/arm/regressor.hpp).
//
// The arm (with joint friction and structural damping) is driven by multisine joint torques;
// samples of (q, qd, qdd, u) are taken every 5 ms for 20 s, the measured torques and
// accelerations get Gaussian noise (a fraction of each signal's RMS), and pi is recovered by
// least squares from [Y(q, qd, qdd)] pi = [u; 0] (the deflection rows carry no input). The
// recovered model then predicts the torques of a different (validation) run. Exits non-zero
// if the noise-free estimate is not exact (1e-6), if 1% torque noise gives torques worse than
// 1% or a stiffness worse than 10%, or if adding 0.1% acceleration noise gives torques worse
// than 5%. The 1% acceleration-noise case is reported, not judged: plain least squares is
// biased when the regressor itself is noisy.
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cstdio>
#include <flexlink/flexlink.hpp>
#include <flexlink/simulate/rk4.hpp>
#include <random>

using ArmType = flexlink::Arm<2, 2>;
using V = ArmType::Vector;

namespace {

/// Sum of seven sines per joint (0.3-15 Hz, across the arm's modes), 0.28 N m peak at most.
struct Multisine {
  double phase;
  Eigen::Vector2d operator()(double t, const V&, const V&) const {
    const double f[7] = {0.31, 0.73, 1.37, 2.11, 3.73, 7.9, 15.3};
    Eigen::Vector2d u = Eigen::Vector2d::Zero();
    for (int k = 0; k < 7; ++k) {
      u(0) += 0.04 * std::sin(2 * M_PI * f[k] * t + phase + 1.1 * k);
      u(1) += 0.02 * std::sin(2 * M_PI * f[k] * t + 2 * phase + 0.7 * k * k);
    }
    return u;
  }
};

struct Samples {
  std::vector<V> q, qd, qdd;
  std::vector<Eigen::Vector2d> u;
};

Samples simulate(const ArmType& arm, const Multisine& input, double duration) {
  flexlink::Rk4Options options;
  options.duration = duration;
  options.outputStep = 0.005;
  flexlink::Trajectory<ArmType> run;
  flexlink::simulateRk4(arm, V::Zero(), V::Zero(), input, options, run);
  Samples s;
  for (std::size_t k = 0; k < run.size(); ++k) {
    s.q.push_back(run.q[k]);
    s.qd.push_back(run.qd[k]);
    s.u.push_back(run.u[k]);
    s.qdd.push_back(flexlink::forwardDynamics(arm, run.q[k], run.qd[k], run.u[k]));
  }
  return s;
}

/// Stacked regressor and measured generalised forces; noise relative to each signal's RMS.
void stack(const ArmType& arm, const Samples& s, double noiseU, double noiseQdd, std::mt19937& rng,
           Eigen::MatrixXd& Y, Eigen::VectorXd& tau) {
  const int N = 6;
  const Eigen::Index P = Y.cols(), rows = static_cast<Eigen::Index>(s.q.size()) * N;
  Y.resize(rows, P);
  tau.setZero(rows);
  V qddRms = V::Zero();
  Eigen::Vector2d uRms = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < s.q.size(); ++k) {
    qddRms += s.qdd[k].cwiseAbs2();
    uRms += s.u[k].cwiseAbs2();
  }
  qddRms = (qddRms / static_cast<double>(s.q.size())).cwiseSqrt();
  uRms = (uRms / static_cast<double>(s.q.size())).cwiseSqrt();
  std::normal_distribution<double> gauss(0.0, 1.0);
  flexlink::RegressorMatrix<ArmType> Yk(N, P);
  for (std::size_t k = 0; k < s.q.size(); ++k) {
    V qdd = s.qdd[k];
    for (int c = 0; c < N; ++c) qdd(c) += noiseQdd * qddRms(c) * gauss(rng);
    flexlink::regressor(arm, s.q[k], s.qd[k], qdd, Yk);
    Y.middleRows(static_cast<Eigen::Index>(k) * N, N) = Yk;
    for (int j = 0; j < 2; ++j)
      tau(static_cast<Eigen::Index>(k) * N + j) = s.u[k](j) + noiseU * uRms(j) * gauss(rng);
  }
}

Eigen::VectorXd leastSquares(const Eigen::MatrixXd& Y, const Eigen::VectorXd& tau,
                             double* condition) {
  const Eigen::VectorXd scale = Y.colwise().norm().cwiseMax(1e-300).cwiseInverse();
  const Eigen::MatrixXd scaled = Y * scale.asDiagonal();
  if (condition) {
    const Eigen::VectorXd sv = Eigen::BDCSVD<Eigen::MatrixXd>(scaled).singularValues();
    *condition = sv(0) / sv(sv.size() - 1);
  }
  return scale.asDiagonal() * Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(scaled).solve(tau);
}

}  // namespace

int main() {
  flexlink::ArmParameters parameters = flexlink::deLucaSiciliano1991Arm();
  parameters.damping = {{0.01, 0.02}, flexlink::Damping::Structural::SqrtStiffness, 0.1};
  const ArmType arm(parameters);
  const auto layout = flexlink::regressorLayout(arm);
  const Eigen::VectorXd pi = flexlink::regressorParameters(arm);
  const Eigen::Index P = pi.size();

  std::mt19937 rng(2026);
  const Samples training = simulate(arm, Multisine{0.0}, 20.0);
  const Samples validation = simulate(arm, Multisine{1.9}, 10.0);
  std::printf("paper arm, %ld parameters; %zu training samples, %zu validation samples\n",
              static_cast<long>(P), training.q.size(), validation.q.size());

  Eigen::MatrixXd Y(0, P), Yv(0, P);
  Eigen::VectorXd tau, tauv;
  stack(arm, validation, 0.0, 0.0, rng, Yv, tauv);
  auto torqueError = [&](const Eigen::VectorXd& estimate) {
    const Eigen::VectorXd predicted = Yv * estimate;
    double err = 0.0, ref = 0.0;
    for (Eigen::Index r = 0; r < tauv.size(); r += 6) {  // joint rows: the torques
      for (int j = 0; j < 2; ++j) {
        err += std::pow(predicted(r + j) - tauv(r + j), 2);
        ref += std::pow(tauv(r + j), 2);
      }
    }
    return std::sqrt(err / ref);
  };
  auto groupError = [&](const Eigen::VectorXd& estimate, flexlink::RegressorParameter::Kind kind,
                        double* worst) {
    double err = 0.0, ref = 0.0;
    *worst = 0.0;
    for (Eigen::Index p = 0; p < P; ++p) {
      if (layout[static_cast<std::size_t>(p)].kind != kind) continue;
      err += std::pow(estimate(p) - pi(p), 2);
      ref += std::pow(pi(p), 2);
      if (pi(p) != 0.0) *worst = std::max(*worst, std::abs(estimate(p) / pi(p) - 1.0));
    }
    return std::sqrt(err / ref);
  };

  int status = 0;
  const double cases[][2] = {{0.0, 0.0}, {0.01, 0.0}, {0.01, 0.001}, {0.01, 0.01}};
  for (const auto& c : cases) {
    const double noise = c[0], noiseQdd = c[1];
    stack(arm, training, noise, noiseQdd, rng, Y, tau);
    double condition = 0.0;
    const Eigen::VectorXd estimate = leastSquares(Y, tau, &condition);
    std::printf(
        "\nnoise %.1f%% of RMS on u, %.1f%% on qdd; condition number (scaled columns) %.3g\n",
        noise * 100, noiseQdd * 100, condition);
    std::printf("  group       count  |error|/|pi|  worst relative\n");
    using Kind = flexlink::RegressorParameter::Kind;
    const char* names[] = {"inertia", "stiffness", "damping"};
    double total = 0.0;
    for (Kind kind : {Kind::Inertia, Kind::Stiffness, Kind::Damping}) {
      int count = 0;
      for (const auto& p : layout) count += p.kind == kind;
      double worst = 0.0;
      const double e = groupError(estimate, kind, &worst);
      total = std::max(total, e);
      std::printf("  %-10s  %5d  %12.2e  %14.2e\n", names[static_cast<int>(kind)], count, e, worst);
    }
    const double predicted = torqueError(estimate), truth = torqueError(pi);
    std::printf("  validation torques: relative RMS error %.2e (true parameters: %.1e)\n",
                predicted, truth);
    double stiffnessWorst = 0.0;
    groupError(estimate, Kind::Stiffness, &stiffnessWorst);
    if (noise == 0.0 && total > 1e-6) status = 1;  // exact without noise
    if (noise > 0.0 && noiseQdd == 0.0 && (predicted > 0.01 || stiffnessWorst > 0.1)) status = 1;
    if (noiseQdd == 0.001 && predicted > 0.05) status = 1;
    if (noiseQdd >= 0.01) {
      std::printf(
          "  (noisy accelerations bias least squares, errors in variables: filter qdd\n"
          "   or use a total-least-squares / instrumental-variable estimator)\n");
    }
  }
  std::printf("\n%s\n", status == 0 ? "identification OK" : "identification FAILED");
  return status;
}
