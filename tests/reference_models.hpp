// Independent computations shared by the tests of the nonlinear and geometrically exact models:
// B by brute-force quadrature of the point Jacobians, h from finite differences of B, point
// Jacobians by differences of the positions, and the fitted order of a power law.
#pragma once

#include <Eigen/Core>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>
#include <vector>

#include "flexlink/flexlink.hpp"

namespace flexlink::test {

/// B by brute force: sum over Gauss points (30-point rule, 24 panels per link) of rho w J^T J with
/// the point Jacobians of kinematics.hpp, plus hubs and payload.
inline Eigen::MatrixXd bruteForceInertia(const DynamicArm& arm, const Eigen::VectorXd& q) {
  using Rule = boost::math::quadrature::gauss<double, 30>;
  const int n = arm.links(), N = arm.coordinates();
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(N, N), J(2, N);
  Eigen::RowVectorXd angular = Eigen::RowVectorXd::Zero(N);  // d alpha_i / dq
  for (int i = 0; i < n; ++i) {
    const LinkParameters& L = arm.link(i);
    angular(i) = 1.0;
    B += L.hubInertia * angular.transpose() * angular;
    if (i > 0) {
      pointJacobian(arm, i, 0.0, q, J);
      B += L.hubMass * J.transpose() * J;
    }
    const int panels = 24;
    const double h = L.length / panels;
    for (int p = 0; p < panels; ++p) {
      for (std::size_t k = 0; k < Rule::abscissa().size(); ++k) {
        for (int sign : {1, -1}) {
          if (sign < 0 && Rule::abscissa()[k] == 0.0) continue;
          const double x = (p + 0.5) * h + sign * 0.5 * h * Rule::abscissa()[k];
          pointJacobian(arm, i, x, q, J);
          B += L.density * 0.5 * h * Rule::weights()[k] * J.transpose() * J;
        }
      }
    }
    for (int j = 0; j < arm.modes(i); ++j)
      angular(arm.offset(i) + j) = arm.tipSlopes()(arm.offset(i) + j);
  }
  pointJacobian(arm, n - 1, arm.link(n - 1).length, q, J);
  B += arm.parameters().payload.mass * J.transpose() * J;
  B += arm.parameters().payload.inertia * angular.transpose() * angular;
  return B;
}

/// h = Bdot qd - 1/2 d(qd^T B qd)/dq (eq. 26) with dB/dq_k by central differences.
inline Eigen::VectorXd christoffelBias(const DynamicArm& arm, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& qd) {
  const int N = arm.coordinates();
  Eigen::VectorXd h = Eigen::VectorXd::Zero(N);
  const double step = 1e-5;
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += step;
    qm(k) -= step;
    const Eigen::MatrixXd dB = (inertia(arm, qp) - inertia(arm, qm)) / (2 * step);
    const Eigen::VectorXd dBqd = dB * qd;
    h += dBqd * qd(k);
    h(k) -= 0.5 * qd.dot(dBqd);
  }
  return h;
}

/// d p / d q (2 x N) of the point at abscissa x on `link` by central differences of its
/// position (step 1e-6).
inline Eigen::MatrixXd pointJacobianByDifferences(const DynamicArm& arm, int link, double x,
                                                  const Eigen::VectorXd& q) {
  Eigen::MatrixXd fd(2, arm.coordinates());
  for (int k = 0; k < arm.coordinates(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += 1e-6;
    qm(k) -= 1e-6;
    fd.col(k) = (pointPosition(arm, link, x, qp) - pointPosition(arm, link, x, qm)) / 2e-6;
  }
  return fd;
}

/// The least-squares slope of log y over log x.
inline double fittedSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace flexlink::test
