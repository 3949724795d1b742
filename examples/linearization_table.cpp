// Arm-level modal analysis of the paper's arm (Sec. VI): how the natural frequencies of the
// linearised arm change with theta_2, with the joints clamped and with the joints free, and
// the state-space model of one configuration for controller design.
//
// Prints the table; exits non-zero unless (a) every frequency of the free-joint modes equals
// |Im lambda| / 2 pi of an eigenvalue of the state matrix A from linearize() (two independent
// routes), (b) the table is symmetric in theta_2 -> -theta_2 (the arm's mirror symmetry), and
// (c) the first clamped frequency moves with theta_2 (the configuration dependence the paper
// points out: its boundary conditions are computed at theta_2 = +-pi/2).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <flexlink/flexlink.hpp>
#include <vector>

int main() {
  using ArmType = flexlink::Arm<2, 2>;
  using V = ArmType::Vector;
  const ArmType arm(flexlink::deLucaSiciliano1991Arm());
  std::printf("paper arm: natural frequencies [Hz] vs theta2 (theta1 = 0, zero deflections)\n");
  std::printf("%12s | %-39s | %s\n", "theta2[deg]", "joints clamped", "joints free (2 rigid = 0)");
  int status = 0;
  std::vector<double> first;
  for (int degrees = -90; degrees <= 90; degrees += 15) {
    V q0 = V::Zero();
    q0(1) = degrees * M_PI / 180.0;
    const flexlink::ArmModes clamped = flexlink::armModes(arm, q0, true);
    const flexlink::ArmModes free = flexlink::armModes(arm, q0, false);
    std::printf("%12d |", degrees);
    for (int k = 0; k < 4; ++k) std::printf(" %9.4f", clamped.frequencyHz(k));
    std::printf(" |");
    for (int k = 2; k < 6; ++k) std::printf(" %9.4f", free.frequencyHz(k));
    std::printf("\n");
    first.push_back(clamped.frequencyHz(0));
    // the same frequencies from the eigenvalues of the state matrix
    const auto lin = flexlink::linearize(arm, q0);
    const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(lin.A).eigenvalues();
    std::vector<double> fromA;
    for (int k = 0; k < lambda.size(); ++k) {
      if (lambda(k).imag() > 1e-6) fromA.push_back(lambda(k).imag() / (2 * M_PI));
    }
    std::sort(fromA.begin(), fromA.end());
    if (fromA.size() != 4) status = 1;
    for (std::size_t k = 0; k < fromA.size() && k < 4; ++k) {
      const double f = free.frequencyHz(static_cast<int>(k) + 2);
      if (std::abs(fromA[k] - f) > 1e-8 * f) status = 1;
    }
  }
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (std::abs(first[k] - first[first.size() - 1 - k]) > 1e-10) status = 1;  // mirror symmetry
  }
  const double spread =
      *std::max_element(first.begin(), first.end()) - *std::min_element(first.begin(), first.end());
  std::printf("first clamped frequency varies by %.4f Hz over theta2 in [-90, 90] deg\n", spread);
  if (spread < 0.01) status = 1;

  // state-space model at theta2 = pi/2 for a controller: x = (q, qd), u = joint torques
  V q0 = V::Zero();
  q0(1) = M_PI / 2;
  const auto lin = flexlink::linearize(arm, q0);
  std::printf("\nB_u at theta2 = 90 deg (rows qdd, columns u1, u2):\n");
  for (int r = 6; r < 12; ++r) std::printf("  %+12.5f %+12.5f\n", lin.Bu(r, 0), lin.Bu(r, 1));
  std::printf("%s\n", status == 0 ? "linearisation table OK" : "linearisation table FAILED");
  return status;
}
